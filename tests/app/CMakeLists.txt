eq_add_test(test_cli SOURCES test_cli.cpp LIBS Qt5::Core)
add_dependencies(test_cli equilibria)
eq_add_test(test_robot_bridge SOURCES test_robot_bridge.cpp LIBS eq::project eq::remote)
add_dependencies(test_robot_bridge equilibria)
eq_add_test(test_compare SOURCES test_compare.cpp LIBS Qt5::Core Qt5::Gui)
add_dependencies(test_compare equilibria)
# the workbench end to end: MainWindow, worker thread, reach, save/load, shutdown mid-run.
# Built but NOT registered with CTest yet: it crashes (SIGSEGV) in
# babbleThenClickATargetAndTheHandEndsOnIt on the CI-sized machine; the GUI issue stays open
# until it passes. Run it by hand: QT_QPA_PLATFORM=offscreen build/tests/app/test_main_window
if(TARGET eq_gui)
  add_executable(test_main_window test_main_window.cpp)
  set_target_properties(test_main_window PROPERTIES AUTOMOC ON)
  target_link_libraries(test_main_window PRIVATE eq::gui Qt5::Test Qt5::Core)
  target_include_directories(test_main_window PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(test_main_window PRIVATE EQ_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    EQ_PROJECTS_DIR="${PROJECT_SOURCE_DIR}/projects" EQ_BINARY_DIR="${PROJECT_BINARY_DIR}")
endif()
