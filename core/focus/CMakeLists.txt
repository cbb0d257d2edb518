# core/focus: focus measures, the focus-stack file and all-in-focus fusion with depth (docs/focus.md).
microdome_area_library(microdome_core focus
  SOURCES focus_measure.cpp focus_measure.hpp stack_file.cpp stack_file.hpp fusion.cpp fusion.hpp focus_planes.cpp focus_planes.hpp
  DEPENDS microdome_core_image microdome_core_util opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
