# tests for core/base
eq_add_test(test_rng SOURCES test_rng.cpp LIBS eq::base)
eq_add_test(test_json_text_scan SOURCES test_json_text_scan.cpp LIBS eq::json_text)
