add_executable(equilibria main.cpp cli.h application.cpp cli_common.cpp cli_settle.cpp cli_run.cpp
  cli_signals.h cli_signals.cpp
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
# run manifests (issue 17): the build facts are baked in at configure time, on this file only
target_sources(equilibria PRIVATE run_manifest.h run_manifest.cpp cli_verify.cpp)
# `equilibria bench`: the table of issue 11 with the peer (tests/bench/peer_sqp.py) beside
target_sources(equilibria PRIVATE cli_bench.cpp bench_problem.h)
set_source_files_properties(cli_bench.cpp PROPERTIES COMPILE_DEFINITIONS
  "EQ_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
execute_process(COMMAND git rev-parse HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE EQ_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET RESULT_VARIABLE eq_git_result)
if(NOT eq_git_result EQUAL 0)
  set(EQ_GIT_COMMIT "unknown")
endif()
execute_process(COMMAND git status --porcelain --untracked-files=no
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE eq_git_dirty ERROR_QUIET)
if(eq_git_dirty)
  string(APPEND EQ_GIT_COMMIT "-dirty")
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" eq_build_type_upper)
set(eq_build_flags "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${eq_build_type_upper}}")
if(EQ_NATIVE_ISA)
  string(APPEND eq_build_flags " -march=x86-64-v3")
endif()
list(JOIN EQ_ARITHMETIC_OPTIONS " " eq_arithmetic_flags)
string(APPEND eq_build_flags " ${eq_arithmetic_flags}")
string(STRIP "${eq_build_flags}" eq_build_flags)
set_source_files_properties(run_manifest.cpp PROPERTIES COMPILE_DEFINITIONS
  "EQ_GIT_COMMIT=\"${EQ_GIT_COMMIT}\";EQ_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";EQ_BUILD_FLAGS=\"${eq_build_flags}\";EQ_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\"")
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
    gui_screenshot.cpp gui_sweep_view.cpp gui_tooltips.h gui_tooltips.cpp
    ${PROJECT_SOURCE_DIR}/resources/equilibria.qrc)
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
