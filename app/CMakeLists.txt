# boresight: the command-line tool. Each subcommand lives in its own file under cli/.
add_executable(boresight
  cli/main.cc
  cli/simulate_command.cc
  cli/calibrate_command.cc
  cli/info_command.cc
  cli/export_command.cc
  cli/interrupts.cc
  cli/options_command.cc)
target_compile_options(boresight PRIVATE ${BORESIGHT_WARNINGS})
target_link_libraries(boresight PRIVATE boresight_util CLI11::CLI11)
foreach(layer boresight_sim boresight_pipeline)
  if(TARGET ${layer})
    target_link_libraries(boresight PRIVATE ${layer})
  endif()
endforeach()

install(TARGETS boresight RUNTIME DESTINATION bin)

# boresight-studio: the desktop application (Qt 6 + VTK), only with the GUI enabled.
if(BORESIGHT_BUILD_GUI)
  add_subdirectory(studio)
endif()
