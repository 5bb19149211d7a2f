add_executable(equilibria main.cpp cli.h application.cpp cli_common.cpp cli_settle.cpp cli_run.cpp)
target_include_directories(equilibria PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(equilibria PRIVATE eq::project eq::eval eq::learn eq::plant Qt5::Core
  Qt5::Widgets)
install(TARGETS equilibria RUNTIME DESTINATION bin)
