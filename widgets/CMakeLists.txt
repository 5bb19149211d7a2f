# eq_widgets: small dumb views (STYLE.md §9): they draw value snapshots and emit what the user asked.
add_library(eq_widgets STATIC
  arm_view.h arm_view.cpp
  eq_plot.h eq_plot.cpp plot_export.h plot_export.cpp
  workspace_plot.h workspace_plot.cpp
  error_curve_plot.h error_curve_plot.cpp
  stimulation_histogram.h stimulation_histogram.cpp
  stimulation_bars.h stimulation_bars.cpp
  antagonist_scatter.h antagonist_scatter.cpp
  stiffness_ellipse_plot.h stiffness_ellipse_plot.cpp
  comparison_plot.h comparison_plot.cpp
  parameter_panel.h parameter_panel.cpp
  cocontraction_panel.h cocontraction_panel.cpp
  run_controls.h run_controls.cpp
  reach_panel.h reach_panel.cpp
  history_view.h history_view.cpp)
add_library(eq::widgets ALIAS eq_widgets)
set_target_properties(eq_widgets PROPERTIES AUTOMOC ON AUTORCC ON)
target_include_directories(eq_widgets PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(eq_widgets PUBLIC eq::session Qt5::Widgets Qt5::PrintSupport
  QCustomPlot::QCustomPlot)
