# boresight-studio: the desktop application; all of it lives in ui/ (boresight_ui).
set(CMAKE_AUTORCC ON)
add_executable(boresight-studio main.cc studio.qrc)
target_compile_options(boresight-studio PRIVATE ${BORESIGHT_WARNINGS})
target_link_libraries(boresight-studio PRIVATE boresight_ui)
install(TARGETS boresight-studio RUNTIME DESTINATION bin)
