add_executable(equilibria main.cpp cli.h application.cpp cli_common.cpp cli_settle.cpp cli_run.cpp
  cli_robot.cpp cli_stiffen.cpp beyond_report.h)
# sweeps: one process per run, locally or as a Slurm job array, and their collected summary
target_sources(equilibria PRIVATE cli_sweep_plan.h cli_sweep_plan.cpp cli_sweep.cpp
  cli_sweep_slurm.h cli_sweep_slurm.cpp cli_sweep_status.cpp)
# the method comparison and the paper's figures (QCustomPlot, exported offscreen)
target_sources(equilibria PRIVATE cli_compare.cpp compare_report.h compare_report.cpp run_files.h run_files.cpp cli_figures.cpp
  figures/figures.h
  figures/figure_io.cpp figures/run_figures.cpp figures/stiffness_figures.cpp
  figures/robot_figures.cpp figures/compare_figures.cpp figures/tracking_figures.cpp)
target_link_libraries(equilibria PRIVATE QCustomPlot::QCustomPlot Qt5::PrintSupport)
target_include_directories(equilibria PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(equilibria PRIVATE eq::run eq::project eq::eval eq::learn eq::plant eq::remote Qt5::Core
  Qt5::Widgets)
install(TARGETS equilibria RUNTIME DESTINATION bin)

# the desktop workbench: MainWindow (wiring only) in a library that the GUI tests link too
target_sources(equilibria PRIVATE gui_command.cpp)
target_compile_definitions(equilibria PRIVATE EQ_VERSION="${PROJECT_VERSION}")
if(EQ_BUILD_GUI)
  add_library(eq_gui STATIC main_window.h main_window.cpp gui_session_wiring.cpp
    gui_project_actions.cpp gui_setting_command.h gui_setting_command.cpp gui_screenshot.h
    gui_screenshot.cpp gui_sweep_view.cpp ${PROJECT_SOURCE_DIR}/resources/equilibria.qrc)
  add_library(eq::gui ALIAS eq_gui)
  set_target_properties(eq_gui PROPERTIES AUTOMOC ON AUTORCC ON)
  target_include_directories(eq_gui PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_definitions(eq_gui PRIVATE EQ_SOURCE_PROJECTS_DIR="${PROJECT_SOURCE_DIR}/projects")
  target_link_libraries(eq_gui PUBLIC eq::widgets eq::session Qt5::Widgets)
  target_link_libraries(equilibria PRIVATE eq::gui)
  target_compile_definitions(equilibria PRIVATE EQ_HAVE_GUI)
  install(FILES ${PROJECT_SOURCE_DIR}/resources/equilibria.desktop DESTINATION share/applications)
  install(FILES ${PROJECT_SOURCE_DIR}/resources/equilibria.svg
          DESTINATION share/icons/hicolor/scalable/apps)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/projects/ DESTINATION share/equilibria/projects
          FILES_MATCHING PATTERN "*.json")
endif()
