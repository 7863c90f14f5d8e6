#pragma once
// Files the user keeps (calibrations, reports, sessions) are written atomically: to a
// temporary file beside the target, flushed, then renamed over it. A crash never leaves
// a half-written file and never destroys the previous version.

#include <cstdint>
#include <string>
#include <vector>

namespace boresight {

// Writes `contents` to `path` atomically. Throws Error naming the path on failure (a full disk,
// a read-only folder); the previous file, if any, is then left as it was.
void WriteFileAtomically(const std::string& path, const std::string& contents);

// Several outputs that replace their previous versions together or not at all (as far as the
// file system allows: each rename is atomic, the set is renamed with SIGINT, SIGTERM and SIGHUP
// held back, so an interrupt never separates a calibration from its report).
//   StagedOutputs out;
//   out.Stage("calibration.yaml", yaml);   // temporary file beside it, written and flushed
//   out.Stage("report.json", json);
//   out.Commit();                          // renames; without it the destructor removes them
class StagedOutputs {
 public:
  StagedOutputs() = default;
  ~StagedOutputs();  // removes the temporary files of an uncommitted set
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;

  // Writes the temporary file of `path`. Throws Error naming `path` (nothing is left behind).
  void Stage(const std::string& path, const std::string& contents);
  // Renames every staged file over its target. Throws Error naming the path that failed.
  void Commit();
  // Removes the temporary files (also what the destructor does before Commit).
  void Discard();

 private:
  struct Staged {
    std::string path;
    std::string temp_path;
  };
  std::vector<Staged> staged_;
};

// The temporary name WriteFileAtomically and StagedOutputs use for `path`: a hidden file in the
// same folder, ".<name>.tmp-<pid>".
std::string TemporaryPathFor(const std::string& path);

// Async-signal-safe: removes the temporary files of every StagedOutputs not yet committed or
// discarded in this process. For a signal handler that is about to end the process.
void RemoveStagedFilesFromSignalHandler();

// Reads a whole file. Throws Error naming the path if it cannot be read.
std::string ReadWholeFile(const std::string& path);

// Lower-case hex SHA-256 of a file's bytes (streamed). Throws Error naming the path.
std::string Sha256OfFile(const std::string& path);
// Lower-case hex SHA-256 of a byte string.
std::string Sha256OfBytes(const std::string& bytes);

}  // namespace boresight
