eq_add_test(test_project SOURCES test_project.cpp LIBS eq::project)
eq_add_test(test_pneumatic_arm_json SOURCES test_pneumatic_arm_json.cpp
  LIBS eq::project eq::eval eq::learn eq::plant)
eq_add_test(test_json_reader SOURCES test_json_reader.cpp LIBS eq::project)
eq_add_test(test_atomic_file SOURCES test_atomic_file.cpp LIBS eq::project)
eq_add_test(test_project_checks SOURCES test_project_checks.cpp LIBS eq::project)
# seeded mutants of every bundled project through the loader, in process (issue 16.8)
eq_add_test(test_project_fuzz SOURCES test_project_fuzz.cpp LIBS eq::project TIMEOUT 120)
eq_add_test(test_project_settings SOURCES test_project_settings.cpp LIBS eq::project)
