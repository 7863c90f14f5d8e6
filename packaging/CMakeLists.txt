# Binary packages: `cmake --build build --target package` makes a Debian package of the
# installed executables. Runtime dependencies are computed from the binaries by
# dpkg-shlibdeps; the build dependencies are packaging/debian-packages.txt (the one list the
# README, scripts/ and .ci/run use).
set(CPACK_GENERATOR "DEB;TGZ")
set(CPACK_PACKAGE_NAME "boresight")
set(CPACK_PACKAGE_VENDOR "boresight developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Target-free LiDAR <-> INS/GNSS calibration (boresight and lever arm) for survey drones")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "boresight developers")
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
include(CPack)
