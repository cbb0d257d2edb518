microdome_area_library(microdome_core hdr
  SOURCES hdr_merge.cpp
  DEPENDS microdome_core_session microdome_core_util opencv_core)
# The merge's loops are written branch-free (selects around comparisons and divisions); GCC turns
# them into vector code only when it may assume the floating-point operations do not trap (values
# unchanged; docs/hdr-and-registration.md). Without it the merge takes 6x as long.
set_source_files_properties(hdr_merge.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
