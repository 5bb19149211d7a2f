eq_add_test(test_project SOURCES test_project.cpp LIBS eq::project)
eq_add_test(test_pneumatic_arm_json SOURCES test_pneumatic_arm_json.cpp
  LIBS eq::project eq::eval eq::learn eq::plant)
