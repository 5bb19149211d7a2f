# One test executable per source file, mirroring the tree (STYLE.md §10).
# eq_add_test(<name> SOURCES <files...> LIBS <targets...>)
function(eq_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  set_target_properties(${name} PROPERTIES AUTOMOC ON)
  target_link_libraries(${name} PRIVATE ${T_LIBS} Qt5::Test Qt5::Core)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    EQ_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    EQ_PROJECTS_DIR="${PROJECT_SOURCE_DIR}/projects"
    EQ_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # Qt Test's own watchdog aborts a test function after 300 s ("Received a fatal error"): on a
  # loaded machine test_kernel_paths' 4 runs of one project took longer; the CTest timeout rules
  set(env "QT_QPA_PLATFORM=offscreen" "QTEST_FUNCTION_TIMEOUT=${T_TIMEOUT}000")
  if(EQ_SANITIZE)  # Qt's own exit-time leaks, nothing of ours (tests/lsan.supp)
    list(APPEND env "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0"
         "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")  # undefined behaviour fails the test
  endif()
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${env}" TIMEOUT ${T_TIMEOUT})
endfunction()

foreach(dir core/base core/muscle core/plant core/learn core/eval core/project core/run core/session widgets app)
  if(TARGET eq_${dir} OR EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(EQ_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(fuzz)

# every C++ file formatted as .clang-format says (scripts/check-format.sh --fix reformats);
# skipped, with the reason, where clang-format is not installed
add_test(NAME test_format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-format.sh)
set_tests_properties(test_format PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
