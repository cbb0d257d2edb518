# The Debian package: cpack builds the .deb into a temporary folder, dpkg-deb extracts it into a
# temporary root, and the packaged CLI runs from there (package_test.sh).
if(NOT TARGET microdome OR NOT TARGET microdome_man)
  return()
endif()
find_program(MICRODOME_DPKG_DEB dpkg-deb)
if(NOT MICRODOME_DPKG_DEB)
  message(STATUS "MicroDome: no dpkg-deb, the packaging test is left out")
  return()
endif()
set(_studio 0)
if(TARGET microdome-studio)
  set(_studio 1)
endif()
add_test(NAME Packaging.DebBuildsInstallsAndRuns
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_BINARY_DIR} ${_studio} ${PROJECT_VERSION})
# RUN_SERIAL: cpack's preinstall step runs the build tool in the build folder.
set_tests_properties(Packaging.DebBuildsInstallsAndRuns PROPERTIES LABELS cli TIMEOUT 300 RUN_SERIAL TRUE)
