microdome_area_library(microdome_core height
  SOURCES height.cpp poisson_dct.cpp bni.cpp height_session.cpp
  DEPENDS microdome_core_util microdome_core_image microdome_core_session Eigen3::Eigen opencv_core opencv_imgproc)
# `#pragma omp simd reduction` in the solvers' dot products: vectorisation only, no OpenMP runtime.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(microdome_core_height PRIVATE -fopenmp-simd)
endif()
