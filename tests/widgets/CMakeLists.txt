if(NOT MICRODOME_BUILD_GUI)
  return()  # no widgets or studio are built (e.g. scripts/test --sanitize)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/gui_test.cmake)

# Need GL (a display; run under xvfb-run -a).
microdome_add_gui_test(NAME test_vtk_view SOURCES test_vtk_view.cpp
  LIBS VTK::FiltersSources VTK::RenderingCore)
# The same adaptor tests at devicePixelRatio 2 (HiDPI): frames and VTK's window in device pixels.
add_test(NAME vtk_view_hidpi COMMAND test_vtk_view)
set_tests_properties(vtk_view_hidpi PROPERTIES LABELS gui TIMEOUT 120 ENVIRONMENT QT_SCALE_FACTOR=2)
microdome_add_gui_test(NAME test_dome_view SOURCES test_dome_view.cpp LIBS microdome_widgets_domeview)
microdome_add_gui_test(NAME test_fit_inspector SOURCES test_fit_inspector.cpp
  LIBS microdome_widgets_fitview microdome_core_sim microdome_core_svbrdf TIMEOUT 300)

# No GL: Qt's offscreen platform.
microdome_add_gui_test(NAME test_fit_options_dialog OFFSCREEN SOURCES test_fit_options_dialog.cpp
  LIBS microdome_widgets_fitview)
microdome_add_gui_test(NAME test_widgets_offscreen OFFSCREEN
  SOURCES test_log_panel.cpp test_image_view.cpp test_session_panel.cpp
  LIBS microdome_widgets_log microdome_widgets_imageview microdome_widgets_session microdome_core_session)
microdome_add_gui_test(NAME test_live_view OFFSCREEN SOURCES test_live_view.cpp
  LIBS microdome_widgets_liveview microdome_devices_sim microdome_core_image TIMEOUT 180)
