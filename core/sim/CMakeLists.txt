# The embedded MERL SGD table (resources/materials): read at configure time into a source file so
# the simulator needs no data files at run time.
set(_csv ${PROJECT_SOURCE_DIR}/resources/materials/merl_sgd_bagher2012_fits.csv)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_csv})
file(READ ${_csv} MICRODOME_MERL_CSV)
set(_gen ${PROJECT_BINARY_DIR}/generated/microdome/merl_sgd_table.cpp)
file(CONFIGURE OUTPUT ${_gen} CONTENT
"// Generated from resources/materials/merl_sgd_bagher2012_fits.csv by core/sim/CMakeLists.txt.\nnamespace md::sim {\nextern const char* const kEmbeddedMerlSgdCsv;\nconst char* const kEmbeddedMerlSgdCsv = R\"MDCSV(@MICRODOME_MERL_CSV@)MDCSV\";\n}\n" @ONLY)

microdome_area_library(microdome_core sim
  SOURCES materials.cpp sample.cpp render.cpp sensor.cpp effects.cpp simulate.cpp rig_truth.cpp targets.cpp ${_gen}
  DEPENDS microdome_core_util microdome_core_color microdome_core_image microdome_core_rig microdome_core_session
          microdome_core_capture microdome_core_hdr opencv_core opencv_imgproc Eigen3::Eigen)
