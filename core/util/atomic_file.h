#pragma once
// Files the user keeps (calibrations, reports, sessions) are written atomically: to a
// temporary file beside the target, flushed, then renamed over it. A crash never leaves
// a half-written file and never destroys the previous version.

#include <atomic>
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

// A large file written in pieces (streamed) that appears under its name only once complete:
// written to TemporaryPathFor(path), which RemoveStagedFilesFromSignalHandler and the
// destructor remove, and renamed over `path` by Commit(). A killed writer leaves no file
// under `path` (at most the hidden temporary one after SIGKILL).
class AtomicFileStream {
 public:
  explicit AtomicFileStream(const std::string& path);  // creates the temporary file; throws Error
  ~AtomicFileStream();                                 // removes it unless committed
  AtomicFileStream(const AtomicFileStream&) = delete;
  AtomicFileStream& operator=(const AtomicFileStream&) = delete;
  // Appends `size` bytes (buffered). Throws Error naming `path` (a full disk).
  void Write(const void* data, std::size_t size);
  // Overwrites bytes already written (e.g. a header completed at the end). Throws Error.
  void WriteAt(std::uint64_t offset, const void* data, std::size_t size);
  std::uint64_t size() const { return size_; }
  // Flushes, syncs and renames the file over `path`. Throws Error (the temporary file removed).
  void Commit();
  const std::string& path() const { return path_; }

 private:
  void Flush();
  [[noreturn]] void Fail(const std::string& what);
  std::string path_;
  std::string temp_path_;
  int fd_ = -1;
  int slot_ = -1;
  std::uint64_t size_ = 0;
  std::vector<char> buffer_;
};

// The temporary name WriteFileAtomically and StagedOutputs use for `path`: a hidden file in the
// same folder, ".<name>.tmp-<pid>".
std::string TemporaryPathFor(const std::string& path);

// Async-signal-safe: removes the temporary files of every StagedOutputs not yet committed or
// discarded in this process. For a signal handler that is about to end the process.
void RemoveStagedFilesFromSignalHandler();

// Reads a whole file. Throws Error naming the path if it cannot be read.
std::string ReadWholeFile(const std::string& path);

// Lower-case hex SHA-256 of a file's bytes (streamed). Throws Error naming the path, and
// Cancelled (core/util/progress.h) once `stop` is set (checked every 64 KiB).
std::string Sha256OfFile(const std::string& path, const std::atomic<bool>* stop = nullptr);
// Lower-case hex SHA-256 of a byte string.
std::string Sha256OfBytes(const std::string& bytes);

namespace detail {
// Whether the CPU's SHA instructions are used (x86-64 with SHA, SSSE3 and SSE4.1).
bool Sha256CpuExtensionsAvailable();
// Sha256OfBytes with or without them (without: the portable code), for tests.
std::string Sha256OfBytesWith(const std::string& bytes, bool use_cpu_extensions);
}  // namespace detail

}  // namespace boresight
