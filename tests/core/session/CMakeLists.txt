# tests for core/session
eq_add_test(test_setting_fields SOURCES test_setting_fields.cpp LIBS eq::session)
eq_add_test(test_guarded_plant SOURCES test_guarded_plant.cpp LIBS eq::session)
eq_add_test(test_reach_player SOURCES test_reach_player.cpp LIBS eq::session)
eq_add_test(test_session_worker SOURCES test_session_worker.cpp LIBS eq::session TIMEOUT 600)
