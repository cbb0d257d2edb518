microdome_area_library(microdome_core session
  SOURCES session.cpp session_lock.cpp result_commit.cpp capture_plan.cpp journal.cpp
  DEPENDS microdome_core_util microdome_core_image microdome_core_rig)
