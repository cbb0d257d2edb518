microdome_area_library(microdome_core normals
  SOURCES normals.cpp ps.cpp sh_normals.cpp normals_session.cpp
  DEPENDS microdome_core_sh microdome_core_height microdome_core_registration microdome_core_calibration microdome_core_session microdome_core_rig
          microdome_core_image microdome_core_util Eigen3::Eigen opencv_core opencv_imgproc)
