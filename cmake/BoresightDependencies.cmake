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
# ROS 2 bags (.db3): Debian's libsqlite3-dev.
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)

# ROS 1 bags: Debian's librosbag-dev (rosbag_storage). Neither of its own descriptions works on
# Debian 12: rosbag_storage.pc requires a pluginlib.pc that is not shipped, and its CMake
# config pulls in ROS 2's pluginlib, whose ament tooling needs Python modules that are not
# installed. So the headers and libraries are found here directly; rosbag/bag.h includes
# pluginlib (ROS 2), which needs class_loader, rcpputils, rcutils and ament_index_cpp headers.
# Optional: without it the "ros1-bag" formats say so when used.
find_path(BORESIGHT_ROSBAG_INCLUDE_DIR rosbag/bag.h)
find_library(BORESIGHT_ROSBAG_STORAGE_LIBRARY rosbag_storage)
find_library(BORESIGHT_ROSCPP_SERIALIZATION_LIBRARY roscpp_serialization)
find_library(BORESIGHT_ROSTIME_LIBRARY rostime)
find_library(BORESIGHT_CPP_COMMON_LIBRARY cpp_common)
find_library(BORESIGHT_CONSOLE_BRIDGE_LIBRARY console_bridge)
set(BORESIGHT_ROSBAG_EXTRA_INCLUDE_DIRS)
set(_rosbag_missing)
foreach(_dir pluginlib class_loader rcpputils rcutils ament_index_cpp)
  if(BORESIGHT_ROSBAG_INCLUDE_DIR AND EXISTS "${BORESIGHT_ROSBAG_INCLUDE_DIR}/${_dir}/${_dir}")
    list(APPEND BORESIGHT_ROSBAG_EXTRA_INCLUDE_DIRS "${BORESIGHT_ROSBAG_INCLUDE_DIR}/${_dir}")
  else()
    list(APPEND _rosbag_missing ${_dir})
  endif()
endforeach()
if(BORESIGHT_ROSBAG_INCLUDE_DIR AND BORESIGHT_ROSBAG_STORAGE_LIBRARY AND
   BORESIGHT_ROSCPP_SERIALIZATION_LIBRARY AND BORESIGHT_ROSTIME_LIBRARY AND
   BORESIGHT_CPP_COMMON_LIBRARY AND BORESIGHT_CONSOLE_BRIDGE_LIBRARY AND NOT _rosbag_missing)
  set(BORESIGHT_HAVE_ROSBAG ON)
  add_library(boresight_rosbag INTERFACE)
  target_include_directories(boresight_rosbag SYSTEM INTERFACE ${BORESIGHT_ROSBAG_INCLUDE_DIR}
                             ${BORESIGHT_ROSBAG_EXTRA_INCLUDE_DIRS})
  target_link_libraries(boresight_rosbag INTERFACE ${BORESIGHT_ROSBAG_STORAGE_LIBRARY}
                        ${BORESIGHT_ROSCPP_SERIALIZATION_LIBRARY} ${BORESIGHT_ROSTIME_LIBRARY}
                        ${BORESIGHT_CPP_COMMON_LIBRARY} ${BORESIGHT_CONSOLE_BRIDGE_LIBRARY})
  target_compile_definitions(boresight_rosbag INTERFACE BORESIGHT_HAVE_ROSBAG)
  message(STATUS "ROS 1 bags: librosbag found")
else()
  set(BORESIGHT_HAVE_ROSBAG OFF)
  message(STATUS "ROS 1 bags: librosbag-dev not found (or incomplete: ${_rosbag_missing}); "
                 "bags are not supported by this build")
endif()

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
