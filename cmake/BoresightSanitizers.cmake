# Compiler flags of the reliability builds (top-level options BORESIGHT_SANITIZE and
# BORESIGHT_FUZZ). They apply to every target, libraries included, so the whole core is checked
# and, for fuzzing, instrumented for coverage. UB reports abort (no recovery) so that tests and
# the fuzzer fail on them.
# EIGEN_MALLOC_ALREADY_ALIGNED=1: under ASan Eigen would switch to its own aligned allocator
# (it reads __SANITIZE_ADDRESS__), while the prebuilt PCL and Ceres allocate with malloc; an
# Eigen vector filled by PCL and freed here would then be freed the wrong way.
set(BORESIGHT_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g -DEIGEN_MALLOC_ALREADY_ALIGNED=1)

if(BORESIGHT_SANITIZE AND BORESIGHT_FUZZ)
  message(FATAL_ERROR "BORESIGHT_SANITIZE and BORESIGHT_FUZZ need build folders of their own")
endif()

if(BORESIGHT_SANITIZE)
  add_compile_options(${BORESIGHT_SANITIZER_FLAGS})
  add_link_options(-fsanitize=address,undefined)
endif()

if(BORESIGHT_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "BORESIGHT_FUZZ needs clang (libFuzzer), e.g. CC=clang-14 CXX=clang++-14")
  endif()
  # fuzzer-no-link: coverage instrumentation everywhere; only the fuzz_* executables link
  # libFuzzer's main (tests/fuzz/CMakeLists.txt).
  add_compile_options(${BORESIGHT_SANITIZER_FLAGS} -fsanitize=fuzzer-no-link)
  add_link_options(-fsanitize=address,undefined)
endif()
