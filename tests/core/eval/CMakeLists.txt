# tests for core/eval
eq_add_test(test_training_metrics SOURCES test_training_metrics.cpp LIBS eq::eval eq::learn eq::plant)
eq_add_test(test_circle_evaluation SOURCES test_circle_evaluation.cpp LIBS eq::eval eq::learn eq::plant)
eq_add_test(test_tracking SOURCES test_tracking.cpp LIBS eq::project eq::eval eq::learn eq::plant
            TIMEOUT 600)
eq_add_test(test_evaluation SOURCES test_evaluation.cpp LIBS eq::eval eq::learn eq::plant)
