add_library(eq_plant STATIC
  plant.h plant.cpp settle.h settle.cpp
  arm2_dynamics.h arm2_dynamics.cpp
  human_arm_params.h human_arm_params.cpp
  human_arm_plant.h human_arm_plant.cpp human_arm_statics.cpp
  cvode_integrator.h cvode_integrator.cpp
  pneumatic_arm_params.h pam_force.h pam_force.cpp pneumatic_arm_plant.h pneumatic_arm_plant.cpp)
add_library(eq::plant ALIAS eq_plant)
target_include_directories(eq_plant PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eq_plant PUBLIC eq::base eq::muscle Eigen3::Eigen PRIVATE SUNDIALS::cvode_shared
  SUNDIALS::nvecserial_shared SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared)

# the robot bridge (docs/robot-protocol.md): RemotePlant, the reference RobotServer and their
# line-delimited JSON transport; POSIX sockets, JSON through QtCore, kept out of eq_plant
add_library(eq_remote STATIC robot_connection.h robot_socket.h robot_socket.cpp
  robot_protocol.h robot_protocol.cpp
  remote_plant.h remote_plant.cpp
  robot_server.h robot_server.cpp)
add_library(eq::remote ALIAS eq_remote)
target_include_directories(eq_remote PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eq_remote PUBLIC eq::plant eq::json_text Qt5::Core)
# the hello reply names the server's version
set_source_files_properties(robot_server.cpp PROPERTIES
  COMPILE_DEFINITIONS EQ_VERSION="${PROJECT_VERSION}")
