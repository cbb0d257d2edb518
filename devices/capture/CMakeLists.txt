# devices/capture: the capture engine. It runs a capture plan on a rig's devices (dome, camera,
# stage), writes frames and the journal durably, merges each condition's HDR image on a worker while
# the next one is captured, chooses exposures adaptively and survives faults and kills. QtCore only:
# the CLI (`microdome capture`) and the studio's Capture panel drive it alike. docs/capture.md.
microdome_area_library(microdome_devices capture QT
  SOURCES capture_engine.cpp capture_engine.hpp capture_options.cpp capture_options.hpp capture_setup.cpp capture_setup.hpp exposure.cpp exposure.hpp
  DEPENDS microdome_devices_api microdome_devices_rig microdome_devices_sim microdome_core_session
          microdome_core_capture microdome_core_hdr microdome_core_focus microdome_core_calibration microdome_core_image microdome_core_rig microdome_core_util Threads::Threads)
