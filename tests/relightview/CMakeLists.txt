# The Relight view (widgets/relightview): QPainter only, so it runs on Qt's offscreen platform.
if(NOT MICRODOME_BUILD_GUI OR NOT TARGET microdome_widgets_relightview)
  return()
endif()
include(${PROJECT_SOURCE_DIR}/tests/widgets/gui_test.cmake)
microdome_add_gui_test(NAME test_relight_view SOURCES test_relight_view.cpp
  LIBS microdome_widgets_relightview microdome_core_export microdome_core_image microdome_core_sim OFFSCREEN TIMEOUT 60)
