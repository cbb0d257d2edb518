# The Fit Inspector: a fitted session's bases (table, NDF chart) and one pixel light by light
# (core/evaluation/pixel_inspection.hpp), on VTK 2-D charts in our Qt6 VtkView adaptor; the fit's
# options dialog.
microdome_area_library(microdome_widgets fitview QT
  SOURCES chart_view.cpp chart_view.hpp fit_inspector.cpp fit_inspector.hpp fit_options_dialog.cpp fit_options_dialog.hpp
  DEPENDS microdome_widgets_vtkview microdome_widgets_log microdome_core_evaluation microdome_core_session Qt6::Widgets Qt6::Concurrent
          VTK::ChartsCore VTK::RenderingContext2D VTK::RenderingContextOpenGL2 VTK::ViewsContext2D VTK::CommonDataModel)
vtk_module_autoinit(TARGETS microdome_widgets_fitview
  MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::RenderingFreeType VTK::RenderingUI
          VTK::RenderingContextOpenGL2)
