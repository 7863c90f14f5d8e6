#pragma once
// Support for the fuzz targets whose readers take a path: each input is written to one file,
// overwritten for every input, in a folder of the process's own that is removed at exit. The
// folder is in memory (/dev/shm) when the machine has it: a disk file costs more than most
// readers (40x fewer executions per second here).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace boresight::fuzz {

// "<folder>/" of this process's input files, created on first use.
inline const std::string& InputFolder() {
  // Never destroyed: the exit handler that removes the folder runs after static destructors.
  static const std::string* const folder = [] {
    const std::string base = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : ".";
    auto* path = new std::string(base + "/boresight-fuzz-" + std::to_string(::getpid()) + "/");
    std::filesystem::create_directories(*path);
    std::atexit([] { std::filesystem::remove_all(InputFolder()); });
    return path;
  }();
  return *folder;
}

// Writes the input to "<InputFolder()>input<suffix>" and returns its path.
inline std::string WriteInputFile(const std::uint8_t* data, std::size_t size,
                                  const std::string& suffix) {
  const std::string path = InputFolder() + "input" + suffix;
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, file) != size) std::abort();
  std::fclose(file);
  return path;
}

}  // namespace boresight::fuzz
