# The height-field view: a session's heights as a 3D surface in µm (colour by height or textured,
# a movable light, pick, profile, tilt removal, level of detail) and its panel with the profile chart.
microdome_area_library(microdome_widgets heightview QT
  SOURCES height_tools.cpp height_tools.hpp height_view.cpp height_view.hpp height_panel.cpp height_panel.hpp
  DEPENDS microdome_widgets_vtkview microdome_widgets_fitview microdome_core_svbrdf microdome_core_session
          microdome_core_util Eigen3::Eigen opencv_core Qt6::Widgets
          VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore VTK::RenderingAnnotation VTK::RenderingOpenGL2)
vtk_module_autoinit(TARGETS microdome_widgets_heightview
  MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::RenderingFreeType VTK::RenderingUI)
