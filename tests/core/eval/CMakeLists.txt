# tests for core/eval
eq_add_test(test_training_metrics SOURCES test_training_metrics.cpp LIBS eq::eval eq::learn eq::plant)
