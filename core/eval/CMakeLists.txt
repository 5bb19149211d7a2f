add_library(eq_eval STATIC evaluation.h evaluation.cpp training_metrics.h training_metrics.cpp
            paper_results.h
            tracking.h tracking.cpp evaluation_config.h evaluation_config.cpp)
add_library(eq::eval ALIAS eq_eval)
target_include_directories(eq_eval PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eq_eval PUBLIC eq::learn eq::plant Eigen3::Eigen)
