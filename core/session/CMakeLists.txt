# eq_session: the worker QObject that owns plant + learner on its own thread (DESIGN.md §5).
add_library(eq_session STATIC
  session_types.h session_types.cpp
  guarded_plant.h guarded_plant.cpp
  setting_fields.h setting_fields.cpp
  session_worker.h session_state.h session_worker.cpp session_jobs.cpp session_compare.cpp
  session_recovery.cpp
  session_host.h session_host.cpp
  reach_player.h reach_player.cpp)
add_library(eq::session ALIAS eq_session)
set_target_properties(eq_session PROPERTIES AUTOMOC ON)
target_include_directories(eq_session PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eq_session PUBLIC eq::run eq::project eq::eval eq::learn eq::plant Qt5::Core)
