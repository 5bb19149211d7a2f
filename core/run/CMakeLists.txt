# eq_run: the one experiment engine (babbling, evaluation schedule, error curve, summary rule,
# progress) that the CLI's run and compare and the workbench's worker drive (issue 10)
add_library(eq_run STATIC experiment_engine.h experiment_engine.cpp run_journal.h run_journal.cpp
            run_checkpoint.h run_checkpoint.cpp)
add_library(eq::run ALIAS eq_run)
target_include_directories(eq_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eq_run PUBLIC eq::project eq::eval eq::learn eq::plant Qt5::Core)
