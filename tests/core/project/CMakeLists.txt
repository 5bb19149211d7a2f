eq_add_test(test_project SOURCES test_project.cpp LIBS eq::project)
