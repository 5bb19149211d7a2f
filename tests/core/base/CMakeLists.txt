# tests for core/base
eq_add_test(test_rng SOURCES test_rng.cpp LIBS eq::base)
