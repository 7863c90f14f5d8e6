#include "core/util/error.h"

namespace boresight {

std::string FileErrorMessage(const std::string& path, std::uint64_t byte_offset,
                             const std::string& problem) {
  return path + ": at byte " + std::to_string(byte_offset) + ": " + problem;
}

std::string FileErrorMessage(const std::string& path, const std::string& problem) {
  return path + ": " + problem;
}

void Require(bool condition, const std::string& message) {
  if (!condition) throw Error(message);
}

}  // namespace boresight
