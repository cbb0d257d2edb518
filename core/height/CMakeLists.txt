microdome_area_library(microdome_core height
  SOURCES height.cpp poisson_dct.cpp bni.cpp height_session.cpp
  DEPENDS microdome_core_util microdome_core_image microdome_core_session Eigen3::Eigen opencv_core opencv_imgproc)
# `#pragma omp simd reduction` in the solvers' dot products: vectorisation only, no OpenMP runtime.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(microdome_core_height PRIVATE -fopenmp-simd)
endif()
# FFTW's real-to-real DCT for the Poisson solver where Debian's libfftw3-dev is installed (OpenCV's
# cv::dct otherwise; docs/normals-and-heights.md).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(MICRODOME_FFTW3F QUIET IMPORTED_TARGET fftw3f)
endif()
if(MICRODOME_FFTW3F_FOUND)
  target_link_libraries(microdome_core_height PUBLIC PkgConfig::MICRODOME_FFTW3F)
  target_compile_definitions(microdome_core_height PRIVATE MICRODOME_HAVE_FFTW=1)
endif()
