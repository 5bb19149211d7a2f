# Benchmarks: plain executables, not CTest tests (they take minutes and measure the machine).
add_executable(bench_training bench_training.cpp)
target_link_libraries(bench_training PRIVATE eq::learn)
target_include_directories(bench_training PRIVATE ${PROJECT_SOURCE_DIR})
add_executable(bench_policy bench_policy.cpp)
target_link_libraries(bench_policy PRIVATE eq::learn)
target_include_directories(bench_policy PRIVATE ${PROJECT_SOURCE_DIR})
