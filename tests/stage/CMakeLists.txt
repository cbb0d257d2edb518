microdome_add_test(NAME test_stage_protocol SOURCES test_zaber_protocol.cpp LIBS microdome_devices_stage LABELS unit)
microdome_add_test(NAME test_stage_zaber SOURCES test_zaber_stage.cpp test_manual_stage.cpp
  LIBS microdome_devices_stage LABELS device TIMEOUT 120)
# A daisy chain of Zaber devices on one port (the driver's X and Y axes).
microdome_add_test(NAME test_zaber_chain SOURCES test_zaber_chain.cpp
  LIBS microdome_devices_stage LABELS device TIMEOUT 60)
