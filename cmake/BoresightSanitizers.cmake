# Compiler flags of the reliability builds (top-level options BORESIGHT_SANITIZE and
# BORESIGHT_FUZZ). They apply to every target, libraries included, so the whole core is checked
# and, for fuzzing, instrumented for coverage. UB reports abort (no recovery) so that tests and
# the fuzzer fail on them.
set(BORESIGHT_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g)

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
