# All find_package calls in one place, with the Debian 12 traps handled
# (see the build notes; each trap was seen on this platform).

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# Trap 2: PCLConfig.cmake looks for VTK (built against Qt 5) for some components.
# Keep VTK out of PCL's configuration and link explicit PCL targets only, never
# ${PCL_LIBRARIES}.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL 1.12 REQUIRED COMPONENTS common sample_consensus segmentation filters
             kdtree search io)
set(CMAKE_DISABLE_FIND_PACKAGE_VTK OFF)

# Trap 4: Ceres 2.1 exports Ceres::ceres.
find_package(Ceres REQUIRED)

# Trap 3: GeographicLib ships only a Find module, outside CMake's default path.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)

find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)

if(BORESIGHT_BUILD_GUI)
  find_package(Qt6 6.2 REQUIRED COMPONENTS Core Gui Widgets Charts Test)
  # Trap 1: VTK::mpi links MPI::MPI_C, which needs the C language and FindMPI first.
  find_package(MPI COMPONENTS C)
  # Never VTK::GUISupportQt: Debian builds it against Qt 5. VTK draws into a native
  # child window instead (ui/view3d).
  find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel CommonColor
               RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation
               RenderingUI InteractionStyle InteractionWidgets FiltersCore FiltersSources
               IOImage)
endif()

if(BORESIGHT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(BORESIGHT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
