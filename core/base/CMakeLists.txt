# eq_base: facts shared by every core library (below core/muscle and core/plant in the layering)
add_library(eq_base STATIC rng.h rng.cpp)
add_library(eq::base ALIAS eq_base)
target_include_directories(eq_base PUBLIC ${PROJECT_SOURCE_DIR})
