# core/svbrdf: the reflectance model (paper eq. 1-2) and the SVBRDF fit (Section 4.2). docs/svbrdf-fit.md
set(_svbrdf_deps microdome_core_util microdome_core_image microdome_core_rig microdome_core_session microdome_core_height
    Eigen3::Eigen opencv_core opencv_imgproc Threads::Threads)
if(TARGET microdome_core_registration)
  list(APPEND _svbrdf_deps microdome_core_registration microdome_core_calibration)
endif()
microdome_area_library(microdome_core svbrdf
  SOURCES model.cpp nnls.cpp fit.cpp fit_options.cpp fit_report.cpp normal_maps.cpp session_fit.cpp
  DEPENDS ${_svbrdf_deps})
if(TARGET microdome_core_registration)
  target_compile_definitions(microdome_core_svbrdf PRIVATE MICRODOME_HAVE_REGISTRATION=1)
endif()
