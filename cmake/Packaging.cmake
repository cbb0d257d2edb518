# The Debian package (scripts/package): install rules for the desktop integration and the man page,
# and CPack's DEB generator. Included by the top CMakeLists.txt after app/.
#   /usr/bin/microdome, /usr/bin/microdome-studio           app/cli, app/studio
#   /usr/share/microdome/rigs, /usr/share/microdome/dome    the rig files (found by devices/rig), the dome layout
#   /usr/share/applications/microdome-studio.desktop        with the studio
#   /usr/share/metainfo/<id>.metainfo.xml                   with the studio
#   /usr/share/icons/hicolor/scalable/apps/microdome.svg    the studio's window icon, and PNGs of it
#     (32x32 .. 256x256) rendered at build time
#   /usr/share/man/man1/microdome.1                         generated from `microdome --help`
set(MICRODOME_HOMEPAGE "https://github.com/microdome/microdome" CACHE STRING "Project homepage (package, AppStream)")
set(MICRODOME_APPSTREAM_ID "io.github.microdome.microdome")
set(MICRODOME_SCREENSHOT_URL "https://raw.githubusercontent.com/microdome/microdome/main/docs/images/capture-panel.png")
set(_pkg ${PROJECT_SOURCE_DIR}/resources/packaging)

install(FILES ${PROJECT_SOURCE_DIR}/resources/dome/default-374.json DESTINATION share/microdome/dome)
install(FILES ${PROJECT_SOURCE_DIR}/resources/studio/icons/microdome.svg
        DESTINATION share/icons/hicolor/scalable/apps)
# PNG sizes of the icon for the hicolor theme, rendered at build time through Qt's SVG plugin.
if(TARGET microdome-studio AND NOT MICRODOME_SANITIZE)
  add_executable(microdome_icon_png ${_pkg}/icon_png.cpp)
  target_link_libraries(microdome_icon_png PRIVATE Qt6::Gui)
  microdome_target_warnings(microdome_icon_png)
  set(_pngs "")
  foreach(_size 32 48 64 128 256)
    set(_png ${PROJECT_BINARY_DIR}/packaging/icons/${_size}x${_size}/microdome.png)
    add_custom_command(OUTPUT ${_png}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/packaging/icons/${_size}x${_size}
      COMMAND ${CMAKE_COMMAND} -E env QT_QPA_PLATFORM=offscreen
              $<TARGET_FILE:microdome_icon_png> ${PROJECT_SOURCE_DIR}/resources/studio/icons/microdome.svg ${_size} ${_png}
      DEPENDS microdome_icon_png ${PROJECT_SOURCE_DIR}/resources/studio/icons/microdome.svg
      COMMENT "Rendering the ${_size}x${_size} icon" VERBATIM)
    list(APPEND _pngs ${_png})
    install(FILES ${_png} DESTINATION share/icons/hicolor/${_size}x${_size}/apps)
  endforeach()
  add_custom_target(microdome_icons ALL DEPENDS ${_pngs})
endif()
if(TARGET microdome-studio)
  configure_file(${_pkg}/microdome.metainfo.xml.in
                 ${PROJECT_BINARY_DIR}/packaging/${MICRODOME_APPSTREAM_ID}.metainfo.xml @ONLY)
  install(FILES ${_pkg}/microdome-studio.desktop DESTINATION share/applications)
  install(FILES ${PROJECT_BINARY_DIR}/packaging/${MICRODOME_APPSTREAM_ID}.metainfo.xml DESTINATION share/metainfo)
endif()

# microdome(1), from the built CLI's --help (help2man when installed, else cmake/ManPage.cmake's own
# generator). Not in a sanitizer build, whose CLI is not for installing.
if(TARGET microdome AND NOT MICRODOME_SANITIZE)
  find_program(MICRODOME_HELP2MAN help2man)
  set(_man ${PROJECT_BINARY_DIR}/packaging/man/microdome.1)
  add_custom_command(OUTPUT ${_man}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/packaging/man
    COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:microdome> -DOUT=${_man}
            -DHELP2MAN=${MICRODOME_HELP2MAN} -P ${PROJECT_SOURCE_DIR}/cmake/ManPage.cmake
    DEPENDS microdome ${PROJECT_SOURCE_DIR}/cmake/ManPage.cmake
    COMMENT "Generating the man page microdome.1 from microdome --help" VERBATIM)
  add_custom_target(microdome_man ALL DEPENDS ${_man})
  install(FILES ${_man} DESTINATION share/man/man1)
endif()

# ---- CPack: one .deb, microdome_<version>_<arch>.deb ----
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME microdome)
set(CPACK_PACKAGE_VENDOR "The MicroDome developers")
set(CPACK_PACKAGE_CONTACT "The MicroDome developers <microdome@users.noreply.github.com>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "microscale reflectance (SVBRDF) and normals capture studio")
set(CPACK_PACKAGE_DESCRIPTION
"MicroDome captures microscale reflectance (SVBRDFs) and surface normals with a microscope
camera, a hemispherical dome of LEDs and an XYZ micro-stage, and turns each capture into normal
maps, height fields in micrometres, basis BRDFs with per-pixel weights, relightable renderings and
exports. The package holds the studio (microdome-studio), the headless CLI (microdome), the
simulated and example rig files and the dome layout.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE ${MICRODOME_HOMEPAGE})
# The shared libraries' packages come from dpkg-shlibdeps (dpkg-dev). Qt loads the SVG icon engine
# and the X11/Wayland platform plugins at run time, which dpkg-shlibdeps cannot see.
find_program(MICRODOME_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(MICRODOME_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(_deps "")
else()
  # Without dpkg-dev: the runtime packages of packaging/debian-packages.txt's -dev packages.
  set(_deps "libqt6core6, libqt6serialport6, libqt6concurrent6, libopencv-core406, libopencv-imgproc406, libopencv-imgcodecs406, libopencv-video406, libceres3, libopenexr-3-1-30, libaravis-0.8-0, libbenchmark1debian, libgoogle-glog0v6, libglib2.0-0, libstdc++6, libc6")
  if(TARGET microdome-studio)
    string(APPEND _deps ", libqt6gui6, libqt6widgets6, libqt6opengl6, libqt6openglwidgets6, libvtk9.1")
  endif()
endif()
if(TARGET microdome-studio)
  list(APPEND _deps "libqt6svg6" "qt6-qpa-plugins")
endif()
string(REPLACE ";" ", " CPACK_DEBIAN_PACKAGE_DEPENDS "${_deps}")
include(CPack)
