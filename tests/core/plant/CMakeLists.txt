eq_add_test(test_arm2_dynamics SOURCES test_arm2_dynamics.cpp LIBS eq::plant)
eq_add_test(test_human_arm_plant SOURCES test_human_arm_plant.cpp LIBS eq::plant)
eq_add_test(test_cvode_integrator SOURCES test_cvode_integrator.cpp LIBS eq::plant)
eq_add_test(test_pneumatic_arm_plant SOURCES test_pneumatic_arm_plant.cpp LIBS eq::plant)
eq_add_test(test_remote_plant SOURCES test_remote_plant.cpp
  LIBS eq::remote eq::project eq::learn eq::plant)
eq_add_test(test_robot_protocol SOURCES test_robot_protocol.cpp LIBS eq::remote)
eq_add_test(test_robot_server SOURCES test_robot_server.cpp
  LIBS eq::remote eq::project eq::plant)
eq_add_test(test_settle SOURCES test_settle.cpp LIBS eq::plant)
