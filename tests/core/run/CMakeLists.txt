# tests for core/run
eq_add_test(test_run_journal SOURCES test_run_journal.cpp LIBS eq::run)
eq_add_test(test_experiment_engine SOURCES test_experiment_engine.cpp LIBS eq::run TIMEOUT 600)
eq_add_test(test_run_checkpoint SOURCES test_run_checkpoint.cpp LIBS eq::run TIMEOUT 300)
