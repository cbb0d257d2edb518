# The fit over several fields with one set of bases (FitInput::part_rows, docs/mosaic-fit.md), in
# one process and distributed over processes (an in-process reducer; Open MPI's below).
microdome_add_test(NAME test_mosaic_fit
  SOURCES test_mosaic_fit.cpp
  LIBS microdome_core_svbrdf microdome_core_session microdome_core_rig
  TIMEOUT 120)
# MICRODOME_MPI: the same fit across Open MPI ranks (mpirun -n 1 and -n 2) against one process.
find_program(MICRODOME_MPIRUN NAMES mpirun mpiexec)
if(MICRODOME_MPI AND MICRODOME_MPIRUN)
  add_executable(test_mosaic_fit_mpi test_mosaic_fit_mpi.cpp ${PROJECT_SOURCE_DIR}/app/cli/mpi/mpi_reducer.cpp)
  target_link_libraries(test_mosaic_fit_mpi PRIVATE microdome_core_svbrdf microdome_core_rig MPI::MPI_CXX GTest::gtest)
  target_include_directories(test_mosaic_fit_mpi PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/app/cli)
  microdome_target_warnings(test_mosaic_fit_mpi)
  # Root (CI containers) needs --allow-run-as-root; shared memory only (no network in a container).
  set(_mpi_flags --oversubscribe)
  execute_process(COMMAND id -u OUTPUT_VARIABLE _uid OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(_uid STREQUAL "0")
    list(APPEND _mpi_flags --allow-run-as-root)
  endif()
  foreach(_n 1 2)
    add_test(NAME MosaicFitMpi.Ranks${_n}GiveTheOneProcessResult
             COMMAND ${MICRODOME_MPIRUN} -n ${_n} ${_mpi_flags} $<TARGET_FILE:test_mosaic_fit_mpi>)
    set_tests_properties(MosaicFitMpi.Ranks${_n}GiveTheOneProcessResult PROPERTIES TIMEOUT 120 LABELS "unit;mpi"
      ENVIRONMENT "OMPI_MCA_btl=self,vader;OMPI_MCA_btl_vader_single_copy_mechanism=none")
  endforeach()
endif()
# End to end on a simulated mosaic (core/mosaic's folder, simulation and fitMosaic).
if(TARGET microdome_core_mosaic)
  microdome_add_test(NAME test_mosaic_fit_e2e
    SOURCES test_mosaic_fit_e2e.cpp
    LIBS microdome_core_mosaic microdome_core_svbrdf microdome_core_session
    TIMEOUT 120)
endif()
