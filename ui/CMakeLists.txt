# boresight_ui: the desktop application's widgets, model and worker. The only code that
# includes Qt or VTK; it calls the core for every computation.
set(CMAKE_AUTOMOC ON)

add_library(boresight_ui STATIC
  main_window.cc main_window.h main_window_files.cc
  model/flight_session_model.cc model/flight_session_model.h model/flight_session_display.cc
  model/manual_decisions.cc
  model/model_files.cc
  model/session_file.cc model/session_file.h
  model/session_types.h
  model/strip_qa_model.cc model/strip_qa_model.h
  model/strip_qa_types.h
  worker/session_worker.cc worker/session_worker.h
  view3d/vtk_view_widget.cc view3d/vtk_view_widget.h
  view3d/cloud_view.cc view3d/cloud_view.h
  view3d/point_splat.cc view3d/point_splat.h
  view3d/splat_cloud_prop.cc view3d/splat_cloud_prop.h
  charts/heading_chart.cc charts/heading_chart.h
  charts/convergence_chart.cc charts/convergence_chart.h
  charts/difference_map_view.cc charts/difference_map_view.h
  charts/profile_view.cc charts/profile_view.h
  panels/slider_spin.cc panels/slider_spin.h
  panels/tuning_panel.cc panels/tuning_panel.h
  panels/plane_panel.cc panels/plane_panel.h
  panels/results_panel.cc panels/results_panel.h
  report/correction_plot.cc report/correction_plot.h
  report/html_report.cc report/html_report.h)
target_include_directories(boresight_ui PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_compile_options(boresight_ui PRIVATE ${BORESIGHT_WARNINGS})
target_link_libraries(boresight_ui
  PUBLIC boresight_util boresight_geometry Qt6::Widgets Qt6::Charts Eigen3::Eigen
         VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::RenderingOpenGL2
         VTK::RenderingUI VTK::RenderingFreeType VTK::RenderingAnnotation
         VTK::InteractionStyle VTK::InteractionWidgets VTK::FiltersCore VTK::FiltersSources
         VTK::IOImage)
# The core layers the application drives (the pipeline brings the ones below it).
foreach(layer boresight_pipeline boresight_qa boresight_sim boresight_flight)
  if(TARGET ${layer})
    target_link_libraries(boresight_ui PUBLIC ${layer})
  endif()
endforeach()
# Registers VTK's OpenGL and FreeType implementations with the object factories.
vtk_module_autoinit(TARGETS boresight_ui
  MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle
          VTK::RenderingUI VTK::RenderingCore)
