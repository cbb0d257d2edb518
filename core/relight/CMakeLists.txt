# Needs the SVBRDF model (core/svbrdf); skipped while that area is not in the tree.
if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../svbrdf/CMakeLists.txt)
  return()
endif()
microdome_area_library(microdome_core relight
  SOURCES render.cpp edits.cpp interactive.cpp enhance.cpp
  DEPENDS microdome_core_svbrdf microdome_core_rig microdome_core_image microdome_core_util opencv_core opencv_imgproc)
