microdome_area_library(microdome_core color
  SOURCES colour.cpp
  DEPENDS Eigen3::Eigen)
