# The height view (widgets/heightview) and the basis BRDF views (widgets/brdfview).
if(NOT MICRODOME_BUILD_GUI)
  return()
endif()
include(${PROJECT_SOURCE_DIR}/tests/widgets/gui_test.cmake)

# The measurements without GL.
microdome_add_test(NAME test_height_tools SOURCES test_height_tools.cpp LIBS microdome_widgets_heightview)
# Rendered pixels and interactions (need a display: xvfb-run -a).
microdome_add_gui_test(NAME test_height_view SOURCES test_height_view.cpp LIBS microdome_widgets_heightview opencv_imgproc TIMEOUT 180)

microdome_add_test(NAME test_brdf_plots SOURCES test_brdf_plots.cpp LIBS microdome_widgets_brdfview)
microdome_add_gui_test(NAME test_brdf_view SOURCES test_brdf_view.cpp LIBS microdome_widgets_brdfview TIMEOUT 120)
