microdome_add_test(NAME test_devices_sim SOURCES test_sim_devices.cpp LIBS microdome_devices_sim LABELS unit TIMEOUT 120)
# The simulated stage's X and Y axes and the camera's window of an object larger than the field.
microdome_add_test(NAME test_sim_stage_xy SOURCES test_sim_stage_xy.cpp LIBS microdome_devices_sim LABELS unit TIMEOUT 60)
