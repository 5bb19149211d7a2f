eq_add_test(test_cli SOURCES test_cli.cpp LIBS Qt5::Core)
add_dependencies(test_cli equilibria)
eq_add_test(test_verify SOURCES test_verify.cpp LIBS Qt5::Core)
add_dependencies(test_verify equilibria)
eq_add_test(test_cli_options SOURCES test_cli_options.cpp LIBS Qt5::Core)
add_dependencies(test_cli_options equilibria)
eq_add_test(test_run_files SOURCES test_run_files.cpp LIBS Qt5::Core)
add_dependencies(test_run_files equilibria)
eq_add_test(test_robot_bridge SOURCES test_robot_bridge.cpp LIBS eq::project eq::remote)
add_dependencies(test_robot_bridge equilibria)
eq_add_test(test_compare SOURCES test_compare.cpp LIBS Qt5::Core Qt5::Gui)
add_dependencies(test_compare equilibria)
# sweeps on the local backend and on a one-node Slurm cluster (skipped where it cannot start)
eq_add_test(test_sweep SOURCES test_sweep.cpp LIBS Qt5::Core TIMEOUT 600)
add_dependencies(test_sweep equilibria)
# its Slurm part on its own, so that CTest reports it as skipped (not passed) without Slurm
add_test(NAME test_sweep_slurm COMMAND test_sweep slurmSweepWithACancelledTaskEqualsTheLocalOne)
set_tests_properties(test_sweep_slurm PROPERTIES TIMEOUT 600
  ENVIRONMENT "QT_QPA_PLATFORM=offscreen;EQ_TEST_SLURM=1" SKIP_REGULAR_EXPRESSION "SKIP   : TestSweep::")
# the workbench end to end: MainWindow, worker thread, reach, save/load, shutdown mid-run.
# (Its earlier SIGSEGV was a co-contraction state carrying a 32-byte-aligned Eigen::Matrix2d
# through a queued signal, which Qt 5 allocates 16-byte aligned; core/session now keeps such
# values on the heap and static_asserts the alignment of every signal type.)
if(TARGET eq_gui)
  eq_add_test(test_main_window SOURCES test_main_window.cpp LIBS eq::gui TIMEOUT 600)
  eq_add_test(test_workbench_evaluations SOURCES test_workbench_evaluations.cpp LIBS eq::gui
              TIMEOUT 900)
  eq_add_test(test_sweep_view SOURCES test_sweep_view.cpp LIBS eq::gui)
  eq_add_test(test_gui_command SOURCES test_gui_command.cpp LIBS Qt5::Gui)
  add_dependencies(test_gui_command equilibria)
endif()
# kill / resume of `equilibria run` (issue 10): SIGKILL at random moments, clean stop signals
eq_add_test(test_run_resume SOURCES test_run_resume.cpp LIBS Qt5::Core TIMEOUT 1500)
add_dependencies(test_run_resume equilibria)
eq_add_test(test_robot_resume SOURCES test_robot_resume.cpp LIBS Qt5::Core TIMEOUT 900)
add_dependencies(test_robot_resume equilibria)
# same bits from every training kernel set and team size (issue 17); runs the fast projects
eq_add_test(test_kernel_paths SOURCES test_kernel_paths.cpp LIBS Qt5::Core TIMEOUT 1500)
add_dependencies(test_kernel_paths equilibria)
