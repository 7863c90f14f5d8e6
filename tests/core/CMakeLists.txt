add_subdirectory(util)
add_subdirectory(geometry)
