if(NOT MICRODOME_BUILD_GUI)
  return()  # no widgets or studio are built (e.g. scripts/test --sanitize)
endif()
include(${PROJECT_SOURCE_DIR}/tests/widgets/gui_test.cmake)

# The main window, its undo stack, settings and translations (needs GL: xvfb-run -a).
microdome_add_gui_test(NAME test_studio SOURCES test_studio.cpp LIBS microdome_studio microdome_core_sim microdome_core_svbrdf TIMEOUT 180)

# The Capture panel (a capture on a small simulated rig: start, pause/resume, cancel and resume)
# and the Device panel (states, All on) in the main window (needs GL: xvfb-run -a).
microdome_add_gui_test(NAME test_capture_panel SOURCES test_capture_panel.cpp
  LIBS microdome_studio microdome_devices_capture microdome_devices_sim microdome_core_session TIMEOUT 300)

# The Stage panel (jog, keys, go to, stop, autofocus) on the Device panel's small simulated rig
# (needs GL: xvfb-run -a).
microdome_add_gui_test(NAME test_stage_panel SOURCES test_stage_panel.cpp
  LIBS microdome_studio microdome_devices_sim TIMEOUT 300)

# The Focus Stack window: a synthetic stack fused on a worker, the depth map, a clicked pixel's focus
# curve (needs GL: xvfb-run -a).
microdome_add_gui_test(NAME test_focus_stack SOURCES test_focus_stack.cpp
  LIBS microdome_studio microdome_core_focus microdome_core_image TIMEOUT 120)

# The calibration wizard end to end on a small perturbed simulated rig (every page: target placed,
# capture, calibration, detection, plot, accept; the Summary, apply, rig reference), and the
# simulated world's placeSample (needs GL: xvfb-run -a).
microdome_add_gui_test(NAME test_calibration_wizard SOURCES test_calibration_wizard.cpp
  LIBS microdome_studio microdome_devices_sim microdome_core_calibration microdome_core_session TIMEOUT 180)

# The Export dialog: fields from the export option table, a PTM and a glTF exported on a worker
# with progress, a missing step named (Qt's offscreen platform: no GL).
microdome_add_gui_test(NAME test_export_dialog SOURCES test_export_dialog.cpp OFFSCREEN
  LIBS microdome_studio microdome_core_export microdome_core_svbrdf microdome_core_session TIMEOUT 120)

# The executable end to end: a screenshot under a display, and the message without one.
add_test(NAME studio_screenshot
  COMMAND sh -c "rm -f \"$1\" \"$2\" && \"$0\" --settings \"$2\" --screenshot \"$1\" && test -s \"$1\""
          $<TARGET_FILE:microdome-studio> ${CMAKE_CURRENT_BINARY_DIR}/studio_test.png
          ${CMAKE_CURRENT_BINARY_DIR}/studio_test_settings.ini)
set_tests_properties(studio_screenshot PROPERTIES LABELS gui TIMEOUT 120)
add_test(NAME studio_no_display_points_to_cli
  COMMAND sh -c "out=$(env -u DISPLAY -u WAYLAND_DISPLAY -u QT_QPA_PLATFORM \"$0\" 2>&1); rc=$?; echo \"$out\"; [ $rc -eq 2 ] && echo \"$out\" | grep -q 'microdome --help'"
          $<TARGET_FILE:microdome-studio>)
set_tests_properties(studio_no_display_points_to_cli PROPERTIES LABELS unit TIMEOUT 30)

# The Mosaic panel and view: a plan from a drawn rectangle, bad input beside its field, a mosaic
# folder's tile states in their colours, the journal followed, double-click opens a tile, the
# stitched result's DeepZoom preview (needs GL for the main window: xvfb-run -a).
microdome_add_gui_test(NAME test_mosaic_panel SOURCES test_mosaic_panel.cpp
  LIBS microdome_studio microdome_core_mosaic microdome_core_export microdome_core_session microdome_core_sim TIMEOUT 60)
