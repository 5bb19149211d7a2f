# eq_base: facts shared by every core library (below core/muscle and core/plant in the layering):
# the random streams and the setting-table descriptor (field_table.h)
add_library(eq_base STATIC rng.h rng.cpp field_table.h field_table.cpp)
add_library(eq::base ALIAS eq_base)
target_include_directories(eq_base PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eq_base PUBLIC Eigen3::Eigen)
