# libFuzzer target for the project loader (scripts/fuzz.sh): only in a clang sanitizer build,
# where `-fsanitize=fuzzer` exists. The loader library gets coverage instrumentation so that the
# fuzzer is guided by the loader's branches, not only by this file's.
if(EQ_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  add_executable(fuzz_project_loader fuzz_project_loader.cpp)
  target_include_directories(fuzz_project_loader PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(fuzz_project_loader PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_project_loader PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_project_loader PRIVATE eq::project)
  target_compile_options(eq_project PRIVATE -fsanitize=fuzzer-no-link)
  # a fixed-time run from the bundled projects (a copy: libFuzzer adds files to its corpus)
  set(EQ_FUZZ_SECONDS 60 CACHE STRING "seconds of fuzz_project_loader in CTest")
  add_test(NAME fuzz_project_loader
    COMMAND ${CMAKE_COMMAND} -E env
      "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1"
      "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0"
      sh -c "rm -rf corpus && mkdir corpus && cp '${PROJECT_SOURCE_DIR}'/projects/*.json corpus/ && \
exec '$<TARGET_FILE:fuzz_project_loader>' -max_total_time=${EQ_FUZZ_SECONDS} -max_len=65536 \
-timeout=10 -rss_limit_mb=2048 -print_final_stats=1 corpus"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz_project_loader PROPERTIES TIMEOUT 600)
endif()
