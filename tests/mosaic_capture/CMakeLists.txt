# The mosaic capture loop on the simulated rig: tiles at the stage's true XY with their truth, the
# travel and no-XY refusals, a stage that stops answering mid-mosaic, cancel and resume.
microdome_add_test(NAME test_mosaic_capture SOURCES test_mosaic_capture.cpp
  LIBS microdome_devices_mosaic microdome_devices_stage microdome_core_mosaic microdome_core_sim LABELS unit TIMEOUT 120)
add_dependencies(test_mosaic_capture microdome)  # the CLI's refusals
