# microdome-studio: the desktop studio (Qt6 Widgets + VTK through widgets/vtkview).
# The window, its document and commands live in the static library `microdome_studio` so tests can
# use them; the executable is main.cpp on top. Translations (translations/*.ts) are compiled with
# Qt's LinguistTools and embedded as resources under :/i18n.
add_library(microdome_studio STATIC
  main_window.cpp main_window.hpp
  capture_panel.cpp capture_panel.hpp
  capture_runner.cpp capture_runner.hpp
  device_panel.cpp device_panel.hpp
  export_dialog.cpp export_dialog.hpp
  focus_stack_dialog.cpp focus_stack_dialog.hpp
  mosaic_panel.cpp mosaic_panel.hpp
  stage_panel.cpp stage_panel.hpp
  calibration_wizard.cpp calibration_wizard.hpp
  calibration_overlay.cpp calibration_overlay.hpp
  calibration_results.cpp calibration_results.hpp
  process_runner.cpp process_runner.hpp
  studio_document.cpp studio_document.hpp
  translations.cpp translations.hpp
  versions.cpp versions.hpp
  ${PROJECT_SOURCE_DIR}/resources/studio/studio.qrc)
set_target_properties(microdome_studio PROPERTIES AUTOMOC ON AUTORCC ON)
target_include_directories(microdome_studio PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(microdome_studio PUBLIC
  microdome_widgets_vtkview microdome_widgets_log microdome_widgets_domeview
  microdome_widgets_imageview microdome_widgets_session microdome_widgets_fitview microdome_widgets_heightview
  microdome_widgets_brdfview microdome_widgets_mosaicview microdome_core_mosaic microdome_core_session
  microdome_core_normals microdome_core_svbrdf microdome_core_height microdome_core_capture
  microdome_devices_capture microdome_devices_focus microdome_devices_rig microdome_devices_sim
  microdome_core_calibration microdome_core_export Qt6::Concurrent
  Qt6::Widgets Qt6::OpenGLWidgets VTK::CommonCore Ceres::ceres OpenEXR::OpenEXR opencv_core)
target_compile_definitions(microdome_studio PRIVATE MICRODOME_ARAVIS_VERSION="${ARAVIS_VERSION}")
# The Relight panel (widgets/relightview).
target_link_libraries(microdome_studio PUBLIC microdome_widgets_relightview)
# The Materials panel (widgets/materialedit).
target_link_libraries(microdome_studio PUBLIC microdome_widgets_materialedit)
microdome_target_warnings(microdome_studio)
# The Capture panel shows the last frame in widgets/liveview's LiveView when it is built (else in a
# plain picture).
if(TARGET microdome_widgets_liveview)
  target_link_libraries(microdome_studio PUBLIC microdome_widgets_liveview)
  target_compile_definitions(microdome_studio PRIVATE MICRODOME_HAVE_LIVEVIEW=1)
endif()

# The Mosaic panel captures through devices/mosaic's MosaicCapture when that area is built (else its
# Capture button is disabled and says so).
if(TARGET microdome_devices_mosaic)
  target_sources(microdome_studio PRIVATE mosaic_capture_runner.cpp mosaic_capture_runner.hpp)
  target_link_libraries(microdome_studio PUBLIC microdome_devices_mosaic)
  target_compile_definitions(microdome_studio PRIVATE MICRODOME_HAVE_MOSAIC_CAPTURE=1)
endif()

# `ninja update_translations` refreshes the .ts files from the studio's and the widgets' sources and
# the core's option tables, whose labels the dialogs show (QT_TRANSLATE_NOOP, core/util/translatable.hpp).
file(GLOB_RECURSE _tr_sources CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/widgets/*.cpp ${PROJECT_SOURCE_DIR}/widgets/*.hpp
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
list(APPEND _tr_sources ${PROJECT_SOURCE_DIR}/core/svbrdf/fit_options.cpp ${PROJECT_SOURCE_DIR}/core/export/options.cpp)
qt_add_translations(microdome_studio
  TS_FILES ${PROJECT_SOURCE_DIR}/translations/microdome_en.ts ${PROJECT_SOURCE_DIR}/translations/microdome_de.ts
  SOURCES ${_tr_sources}
  INCLUDE_DIRECTORIES ${PROJECT_SOURCE_DIR}
  RESOURCE_PREFIX /i18n
  LUPDATE_OPTIONS -no-obsolete -locations none)

add_executable(microdome-studio main.cpp)
set_target_properties(microdome-studio PROPERTIES AUTOMOC ON)
target_link_libraries(microdome-studio PRIVATE microdome_studio)
microdome_target_warnings(microdome-studio)
vtk_module_autoinit(TARGETS microdome-studio microdome_studio
  MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::RenderingFreeType VTK::RenderingUI)
install(TARGETS microdome-studio RUNTIME DESTINATION bin)
