# boresight_ui: the desktop application's widgets, model and worker. The only code that
# includes Qt or VTK; it calls the core for every computation.
set(CMAKE_AUTOMOC ON)

add_library(boresight_ui STATIC
  main_window.cc main_window.h
  view3d/vtk_view_widget.cc view3d/vtk_view_widget.h
  view3d/cloud_view.cc view3d/cloud_view.h
  charts/heading_chart.cc charts/heading_chart.h)
target_include_directories(boresight_ui PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_compile_options(boresight_ui PRIVATE ${BORESIGHT_WARNINGS})
target_link_libraries(boresight_ui
  PUBLIC boresight_util boresight_geometry Qt6::Widgets Qt6::Charts Eigen3::Eigen
         VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::RenderingOpenGL2
         VTK::RenderingUI VTK::RenderingFreeType VTK::RenderingAnnotation
         VTK::InteractionStyle VTK::InteractionWidgets VTK::FiltersCore VTK::FiltersSources
         VTK::IOImage)
# Registers VTK's OpenGL and FreeType implementations with the object factories.
vtk_module_autoinit(TARGETS boresight_ui
  MODULES VTK::RenderingOpenGL2 VTK::RenderingFreeType VTK::InteractionStyle
          VTK::RenderingUI VTK::RenderingCore)
