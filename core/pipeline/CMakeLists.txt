# Layer 'pipeline': the stages as one controller, options as text, exported files.
boresight_add_library(boresight_pipeline
  SOURCES pipeline.cc pipeline_planes.cc pipeline_solver_input.cc pipeline_floor.cc pipeline_options.cc option_docs.cc
          pipeline_flight.cc pipeline_stages.cc pipeline_split.cc manual_decisions.cc
          calibration_io.cc calibration_summary.cc result_json_write.cc result_json_read.cc point_export.cc
  DEPS boresight_flight boresight_calibration boresight_planes boresight_segmentation boresight_geometry
       boresight_util
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
