# Benchmarks: plain executables, not CTest tests (they take minutes and measure the machine).
add_executable(bench_training bench_training.cpp)
target_link_libraries(bench_training PRIVATE eq::learn)
target_include_directories(bench_training PRIVATE ${PROJECT_SOURCE_DIR})
add_executable(bench_policy bench_policy.cpp)
target_link_libraries(bench_policy PRIVATE eq::learn)
target_include_directories(bench_policy PRIVATE ${PROJECT_SOURCE_DIR})
# GUI event-loop latency while babbling runs on the worker thread
if(TARGET eq_gui)
  add_executable(bench_gui_latency bench_gui_latency.cpp)
  target_link_libraries(bench_gui_latency PRIVATE eq::gui)
  target_include_directories(bench_gui_latency PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(bench_gui_latency PRIVATE EQ_PROJECTS_DIR="${PROJECT_SOURCE_DIR}/projects")
endif()
