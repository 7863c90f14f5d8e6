# Binary packages: `cmake --build build --target package` makes a Debian package of the
# installed files: both executables, their man pages, and (with the desktop app) its desktop
# entry, icon and file types (sessions, flight manifests). Runtime dependencies are computed
# from the binaries by dpkg-shlibdeps, plus what the desktop app loads at run time (Mesa's
# OpenGL drivers; Qt's further platform plugins are recommended); the build dependencies are packaging/debian-packages.txt
# (the one list the README, scripts/ and .ci/run use).
include(GNUInstallDirs)

# Man pages, with the version filled in and compressed as Debian policy wants.
find_program(GZIP_PROGRAM gzip REQUIRED)
set(man_pages boresight.1)
if(BORESIGHT_BUILD_GUI)
  list(APPEND man_pages boresight-studio.1)
endif()
set(man_outputs)
foreach(page ${man_pages})
  configure_file(man/${page} ${CMAKE_CURRENT_BINARY_DIR}/man/${page} @ONLY)
  add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/man/${page}.gz
    COMMAND ${GZIP_PROGRAM} -9 -n -f -k ${CMAKE_CURRENT_BINARY_DIR}/man/${page}
    DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/man/${page}
    COMMENT "Compressing man page ${page}")
  list(APPEND man_outputs ${CMAKE_CURRENT_BINARY_DIR}/man/${page}.gz)
endforeach()
add_custom_target(boresight_man_pages ALL DEPENDS ${man_outputs})
install(FILES ${man_outputs} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

if(BORESIGHT_BUILD_GUI)
  install(FILES desktop/boresight-studio.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES desktop/boresight-mime.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/mime/packages
          RENAME boresight.xml)
  set(icons ${PROJECT_SOURCE_DIR}/resources/icons)
  install(FILES ${icons}/boresight.svg
          DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
  foreach(size 16 32 48 64 128 256)
    install(FILES ${icons}/boresight-${size}.png
            DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/${size}x${size}/apps
            RENAME boresight.png)
  endforeach()
endif()

set(CPACK_GENERATOR "DEB;TGZ")
set(CPACK_PACKAGE_NAME "boresight")
set(CPACK_PACKAGE_VENDOR "boresight developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Target-free LiDAR <-> INS/GNSS calibration (boresight and lever arm) for survey drones")
set(CPACK_PACKAGE_DESCRIPTION
    "boresight calibrates how a survey drone's LiDAR is mounted on its INS/GNSS (the boresight
angles and the lever arm) from an ordinary flight over flat surfaces, without targets, and
reports the result with its uncertainty. The package holds the command-line tool boresight
and the desktop application boresight-studio.")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "boresight developers")
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
if(BORESIGHT_BUILD_GUI)
  # Loaded at run time, so dpkg-shlibdeps cannot see them: Mesa's OpenGL drivers (VTK renders
  # with OpenGL; software rendering without a GPU). Merged with the computed list. Qt's xcb
  # platform plugin comes with libqt6gui6 (computed); the others are recommended.
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "libgl1-mesa-dri")
  set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
      "qt6-qpa-plugins, shared-mime-info, desktop-file-utils, hicolor-icon-theme")
endif()
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
include(CPack)

# The installed files as a desktop reads them, and the CLI's version (the studio's is in
# tests/ui).
if(BORESIGHT_BUILD_TESTS)
  add_test(NAME boresight_cli_version COMMAND $<TARGET_FILE:boresight> --version)
  set_tests_properties(boresight_cli_version PROPERTIES
                       PASS_REGULAR_EXPRESSION "^boresight ${PROJECT_VERSION}" LABELS packaging
                       TIMEOUT 30)
  add_test(NAME boresight_man_pages_render
           COMMAND sh -c "for p in \"$@\"; do man -l \"$p\" 2>&1 >/dev/null | grep . && exit 1; \
man -l \"$p\" | grep -q SYNOPSIS || exit 1; done; exit 0" sh ${man_outputs})
  set_tests_properties(boresight_man_pages_render PROPERTIES LABELS packaging TIMEOUT 30)
  if(BORESIGHT_BUILD_GUI)
    find_program(DESKTOP_FILE_VALIDATE desktop-file-validate)
    if(DESKTOP_FILE_VALIDATE)
      add_test(NAME boresight_desktop_entry_valid
               COMMAND ${DESKTOP_FILE_VALIDATE}
                       ${CMAKE_CURRENT_SOURCE_DIR}/desktop/boresight-studio.desktop)
      set_tests_properties(boresight_desktop_entry_valid PROPERTIES LABELS packaging TIMEOUT 30)
    endif()
    add_test(NAME boresight_mime_types
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check-mime-types.sh
                     ${CMAKE_CURRENT_SOURCE_DIR}/desktop/boresight-mime.xml)
    set_tests_properties(boresight_mime_types PROPERTIES LABELS packaging TIMEOUT 60
                         SKIP_RETURN_CODE 77)
  endif()
endif()
