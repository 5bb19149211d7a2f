add_library(eq_muscle STATIC haeufle_mtu.h haeufle_mtu.cpp hatze_activation.h hatze_activation.cpp)
add_library(eq::muscle ALIAS eq_muscle)
target_include_directories(eq_muscle PUBLIC ${PROJECT_SOURCE_DIR})
