# tests for core/muscle
eq_add_test(test_haeufle_mtu SOURCES test_haeufle_mtu.cpp test_support.h LIBS eq::muscle)
eq_add_test(test_hatze_activation SOURCES test_hatze_activation.cpp test_support.h LIBS eq::muscle)
