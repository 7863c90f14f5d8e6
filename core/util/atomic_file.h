#pragma once
// Files the user keeps (calibrations, reports, sessions) are written atomically: to a
// temporary file beside the target, flushed, then renamed over it. A crash never leaves
// a half-written file and never destroys the previous version.

#include <cstdint>
#include <string>

namespace boresight {

// Writes `contents` to `path` atomically. Throws Error naming the path on failure.
void WriteFileAtomically(const std::string& path, const std::string& contents);

// Reads a whole file. Throws Error naming the path if it cannot be read.
std::string ReadWholeFile(const std::string& path);

// Lower-case hex SHA-256 of a file's bytes (streamed). Throws Error naming the path.
std::string Sha256OfFile(const std::string& path);
// Lower-case hex SHA-256 of a byte string.
std::string Sha256OfBytes(const std::string& bytes);

}  // namespace boresight
