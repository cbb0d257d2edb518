# Focus: measures, fusion (synthetic stacks, bad input, the PCB stack from ../shared), autofocus over
# simulated scenes (the comparison of the three measures), focus stacks with their truth, the CLI.
microdome_add_test(NAME test_focus SOURCES test_focus.cpp
  LIBS microdome_core_focus LABELS unit TIMEOUT 300)
microdome_add_test(NAME test_focus_rig SOURCES test_focus_rig.cpp
  LIBS microdome_devices_focus microdome_core_focus Qt6::Core LABELS unit TIMEOUT 600)
add_dependencies(test_focus_rig microdome)
