# eq_base: facts shared by every core library (below core/muscle and core/plant in the layering):
# the random streams and the setting-table descriptor (field_table.h)
add_library(eq_base STATIC rng.h rng.cpp field_table.h field_table.cpp
  number_text.h number_text.cpp)
add_library(eq::base ALIAS eq_base)
target_include_directories(eq_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eq_base PUBLIC Eigen3::Eigen)

# the raw-text scan of JSON (duplicate keys, NUL, depth) that the project loader and the robot
# protocol share, and JSON arrays from vectors; QtCore, so a library of its own beside eq_base
add_library(eq_json_text STATIC json_text_scan.h json_text_scan.cpp json_arrays.h json_arrays.cpp)
add_library(eq::json_text ALIAS eq_json_text)
target_include_directories(eq_json_text PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eq_json_text PUBLIC eq::base Qt5::Core)
