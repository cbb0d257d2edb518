# The capture engine: adaptive exposure, a capture on the simulated rig, determinism, faults,
# bad input, kill-and-resume through the CLI, and capture -> fit -> evaluate against `simulate`.
microdome_add_test(NAME test_capture SOURCES test_capture.cpp
  LIBS microdome_devices_capture microdome_core_sim LABELS unit TIMEOUT 300)
add_dependencies(test_capture microdome)
microdome_add_test(NAME test_capture_cli SOURCES test_capture_cli.cpp
  LIBS microdome_devices_capture microdome_core_sim LABELS cli TIMEOUT 900)
add_dependencies(test_capture_cli microdome)
