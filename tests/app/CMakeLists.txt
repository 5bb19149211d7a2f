eq_add_test(test_cli SOURCES test_cli.cpp LIBS Qt5::Core)
add_dependencies(test_cli equilibria)
