# The Material editor (widgets/materialedit): QPainter only, so it runs on Qt's offscreen platform.
if(NOT MICRODOME_BUILD_GUI OR NOT TARGET microdome_widgets_materialedit OR NOT TARGET microdome_widgets_relightview)
  return()
endif()
include(${PROJECT_SOURCE_DIR}/tests/widgets/gui_test.cmake)
microdome_add_gui_test(NAME test_material_editor SOURCES test_material_editor.cpp
  LIBS microdome_widgets_materialedit microdome_widgets_relightview microdome_core_relight microdome_core_session microdome_core_sim
       OFFSCREEN TIMEOUT 60)
