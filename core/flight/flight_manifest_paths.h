#pragma once
// Internal to the manifest reader and writer (flight_manifest.cc, flight_manifest_write.cc).

#include <filesystem>
#include <string>

namespace boresight::detail {

// The absolute, normalised folder holding `path` (relative paths of a manifest start there).
std::filesystem::path AbsoluteFolderOf(const std::string& path);

}  // namespace boresight::detail
