# The capture engine: adaptive exposure, a capture on the simulated rig, determinism, faults,
# bad input, kill-and-resume through the CLI, and capture -> fit -> evaluate against `simulate`.
microdome_add_test(NAME test_capture SOURCES test_capture.cpp
  LIBS microdome_devices_capture microdome_core_sim LABELS unit TIMEOUT 300)
add_dependencies(test_capture microdome)
# Tall samples: conditions taken at the focus planes an all-on stack chooses (docs/focus.md).
microdome_add_test(NAME test_capture_focus SOURCES test_capture_focus.cpp
  LIBS microdome_devices_capture microdome_core_sim LABELS unit TIMEOUT 300)
microdome_add_test(NAME test_capture_cli SOURCES test_capture_cli.cpp
  LIBS microdome_devices_capture microdome_core_sim LABELS cli TIMEOUT 900)
add_dependencies(test_capture_cli microdome)
# Hardware in the loop: Aravis's fake GigE camera, the dome firmware in simavr, the Zaber emulator.
microdome_add_test(NAME test_capture_hil
  SOURCES test_capture_hil.cpp ${PROJECT_SOURCE_DIR}/tests/dome/bridge_process.cpp
  LIBS microdome_devices_capture microdome_devices_stage microdome_core_sim Qt6::Core util LABELS device TIMEOUT 180)
get_property(_cap_dome_elf GLOBAL PROPERTY MICRODOME_DOME_FIRMWARE_ELF)
get_property(_cap_dome_elf_t2 GLOBAL PROPERTY MICRODOME_DOME_FIRMWARE_TIMER2_ELF)
# tests/dome (configured after this folder) builds the bridge when libsimavr is there.
pkg_check_modules(SIMAVR_FOR_CAPTURE QUIET simavr)
set(_cap_bridge "")
if(SIMAVR_FOR_CAPTURE_FOUND)
  set(_cap_bridge "${PROJECT_BINARY_DIR}/tests/dome/simavr_bridge")
  add_dependencies(test_capture_hil simavr_bridge)
endif()
target_compile_definitions(test_capture_hil PRIVATE
  MICRODOME_SIMAVR_BRIDGE="${_cap_bridge}"
  MICRODOME_DOME_FIRMWARE_ELF="${_cap_dome_elf}"
  MICRODOME_DOME_FIRMWARE_TIMER2_ELF="${_cap_dome_elf_t2}")
