# The basis BRDF views: per basis a VTK polar lobe for a chosen light direction, the 135 degree
# slice of the paper's Fig. 10 and a theta_h - theta_d image; two bases side by side.
microdome_area_library(microdome_widgets brdfview QT
  SOURCES brdf_plots.cpp brdf_plots.hpp brdf_view.cpp brdf_view.hpp
  DEPENDS microdome_widgets_vtkview microdome_widgets_fitview microdome_core_svbrdf microdome_core_evaluation
          Eigen3::Eigen opencv_core Qt6::Widgets
          VTK::CommonCore VTK::CommonDataModel VTK::FiltersSources VTK::RenderingCore VTK::RenderingAnnotation
          VTK::RenderingOpenGL2)
vtk_module_autoinit(TARGETS microdome_widgets_brdfview
  MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::RenderingFreeType VTK::RenderingUI)
