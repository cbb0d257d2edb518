microdome_add_test(NAME test_session
  SOURCES test_session.cpp test_session_faults.cpp test_session_lock.cpp session_fixture.cpp
  LIBS microdome_core_session)
microdome_add_test(NAME test_rig SOURCES test_rig.cpp session_fixture.cpp LIBS microdome_core_rig microdome_core_session)
# `session check` on an incomplete capture and a session without its journal
microdome_add_test(NAME test_session_check_cli SOURCES test_session_check_cli.cpp test_session_lock_cli.cpp session_fixture.cpp
  LIBS microdome_core_session LABELS cli TIMEOUT 120)
add_dependencies(test_session_check_cli microdome)
# results and their history entry committed together (core/session/result_commit.hpp)
microdome_add_test(NAME test_result_commit SOURCES test_result_commit.cpp session_fixture.cpp
  LIBS microdome_core_session microdome_core_height)
