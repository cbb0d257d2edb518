microdome_add_test(NAME test_export SOURCES test_export.cpp
  LIBS microdome_core_export microdome_core_session microdome_core_image microdome_core_rig opencv_imgproc)
add_dependencies(test_export microdome)

# A second reader: VTK's PLY, STL and OBJ readers open the meshes (VTK is there with the GUI).
# VTK's IO modules link its jsoncpp, whose interface names JsonCpp::JsonCpp: found here with VTK's
# own find module and made global, as the VTK targets were imported at the top directory.
if(MICRODOME_BUILD_GUI)
  list(APPEND CMAKE_MODULE_PATH "${VTK_DIR}")
  find_package(JsonCpp MODULE QUIET)
  if(TARGET JsonCpp::JsonCpp)
    set_target_properties(JsonCpp::JsonCpp PROPERTIES IMPORTED_GLOBAL TRUE)
    find_package(VTK QUIET COMPONENTS CommonCore CommonDataModel IOPLY IOGeometry)
  endif()
  if(TARGET VTK::IOPLY AND TARGET VTK::IOGeometry)
    microdome_add_test(NAME test_export_vtk SOURCES test_export_vtk.cpp
      LIBS microdome_core_export microdome_core_session microdome_core_image microdome_core_rig
           VTK::CommonCore VTK::CommonDataModel VTK::IOPLY VTK::IOGeometry)
  endif()
endif()

microdome_add_test(NAME test_export_formats SOURCES test_export_formats.cpp
  LIBS microdome_core_export microdome_core_session microdome_core_image microdome_core_rig microdome_core_relight
       microdome_core_svbrdf opencv_imgproc opencv_imgcodecs)
add_dependencies(test_export_formats microdome)
