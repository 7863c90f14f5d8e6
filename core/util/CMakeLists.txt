configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/core/util/version.h @ONLY)
boresight_add_library(boresight_util
  SOURCES error.cc atomic_file.cc sha256.cc gps_time.cc memory.cc
  DEPS Threads::Threads)
