microdome_area_library(microdome_core rig
  SOURCES rig.cpp dome_layout.cpp led_visibility.cpp
  DEPENDS microdome_core_util Eigen3::Eigen opencv_core)
