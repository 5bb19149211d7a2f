# eq_project: project files <-> config structs. The fields of each section come from the settings
# tables of the structs (core/base/field_table.h) through field_json; one file per section.
add_library(eq_project STATIC json_reader.h json_reader.cpp field_json.h field_json.cpp
  human_arm_json.h human_arm_json.cpp pneumatic_arm_json.h pneumatic_arm_json.cpp
  project.h project.cpp project_sections.h policy_json.cpp model_json.cpp babbling_json.cpp
  evaluation_json.cpp plant_json.cpp state_json.cpp project_settings.h project_settings.cpp
  plant_factory.h plant_factory.cpp atomic_file.h atomic_file.cpp
  project_checks.h project_checks.cpp)
add_library(eq::project ALIAS eq_project)
target_include_directories(eq_project PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eq_project PUBLIC eq::eval eq::learn eq::plant eq::remote eq::json_text Qt5::Core)
