#include "core/util/atomic_file.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/util/error.h"

namespace boresight {
namespace {

// Temporary files being written or staged, for RemoveStagedFilesFromSignalHandler: a fixed
// table of fixed-size names, claimed and released with atomics (no allocation, no lock).
constexpr int kMaxPendingFiles = 16;
constexpr std::size_t kMaxPendingPath = 4096;
struct PendingFile {
  std::atomic<bool> used{false};
  std::atomic<bool> ready{false};  // name complete
  char path[kMaxPendingPath];
};
PendingFile g_pending[kMaxPendingFiles];

// Registers a temporary file; returns its slot, or -1 when the table is full or the name too
// long (the file is then only removed by the normal error paths).
int RegisterPending(const std::string& temp_path) {
  if (temp_path.size() + 1 > kMaxPendingPath) return -1;
  for (int i = 0; i < kMaxPendingFiles; ++i) {
    bool expected = false;
    if (g_pending[i].used.compare_exchange_strong(expected, true)) {
      std::memcpy(g_pending[i].path, temp_path.c_str(), temp_path.size() + 1);
      g_pending[i].ready.store(true);
      return i;
    }
  }
  return -1;
}

void ReleasePending(int slot) {
  if (slot < 0) return;
  g_pending[slot].ready.store(false);
  g_pending[slot].used.store(false);
}

int FindPending(const std::string& temp_path) {
  for (int i = 0; i < kMaxPendingFiles; ++i) {
    if (g_pending[i].ready.load() && temp_path == g_pending[i].path) return i;
  }
  return -1;
}

// Holds SIGINT, SIGTERM and SIGHUP back while it lives (they are delivered afterwards).
class InterruptsHeld {
 public:
  InterruptsHeld() {
    sigset_t held;
    sigemptyset(&held);
    sigaddset(&held, SIGINT);
    sigaddset(&held, SIGTERM);
    sigaddset(&held, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &held, &previous_);
  }
  ~InterruptsHeld() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

 private:
  sigset_t previous_;
};

// Writes and flushes `temp_path`; on failure removes it and throws Error naming `path`.
void WriteTemporaryFile(const std::string& path, const std::string& temp_path,
                        const std::string& contents) {
  const int fd = ::open(temp_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) {
    throw Error(FileErrorMessage(path, std::string("cannot create: ") + std::strerror(errno)));
  }
  const int slot = RegisterPending(temp_path);
  auto fail = [&](const std::string& what) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    ::unlink(temp_path.c_str());
    ReleasePending(slot);
    throw Error(FileErrorMessage(path, what + reason));
  };
  std::size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write: ");
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("cannot flush: ");
  if (::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(temp_path.c_str());
    ReleasePending(slot);
    throw Error(FileErrorMessage(path, "cannot flush: " + reason));
  }
}

}  // namespace

std::string TemporaryPathFor(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::string folder = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  return folder + "." + name + ".tmp-" + std::to_string(::getpid());
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  StagedOutputs output;
  output.Stage(path, contents);
  output.Commit();
}

StagedOutputs::~StagedOutputs() { Discard(); }

void StagedOutputs::Stage(const std::string& path, const std::string& contents) {
  const std::string temp_path = TemporaryPathFor(path);
  WriteTemporaryFile(path, temp_path, contents);
  staged_.push_back({path, temp_path});
}

void StagedOutputs::Commit() {
  const InterruptsHeld held;
  while (!staged_.empty()) {
    const Staged& s = staged_.front();
    if (std::rename(s.temp_path.c_str(), s.path.c_str()) != 0) {
      const std::string reason = std::strerror(errno);
      const std::string path = s.path;
      Discard();
      throw Error(FileErrorMessage(path, "cannot replace: " + reason));
    }
    ReleasePending(FindPending(s.temp_path));
    staged_.erase(staged_.begin());
  }
}

void StagedOutputs::Discard() {
  for (const Staged& s : staged_) {
    ::unlink(s.temp_path.c_str());
    ReleasePending(FindPending(s.temp_path));
  }
  staged_.clear();
}

AtomicFileStream::AtomicFileStream(const std::string& path)
    : path_(path), temp_path_(TemporaryPathFor(path)) {
  fd_ = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd_ < 0) {
    throw Error(FileErrorMessage(path, std::string("cannot create: ") + std::strerror(errno)));
  }
  slot_ = RegisterPending(temp_path_);
  buffer_.reserve(std::size_t{1} << 22);
}

AtomicFileStream::~AtomicFileStream() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(temp_path_.c_str());
    ReleasePending(slot_);
  }
}

void AtomicFileStream::Fail(const std::string& what) {
  const std::string reason = std::strerror(errno);
  ::close(fd_);
  fd_ = -1;
  ::unlink(temp_path_.c_str());
  ReleasePending(slot_);
  throw Error(FileErrorMessage(path_, what + reason));
}

void AtomicFileStream::Flush() {
  std::size_t written = 0;
  while (written < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + written, buffer_.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail("cannot write: ");
    }
    written += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void AtomicFileStream::Write(const void* data, std::size_t size) {
  if (fd_ < 0) throw Error(FileErrorMessage(path_, "written after it was committed or failed"));
  const char* bytes = static_cast<const char*>(data);
  if (buffer_.size() + size > buffer_.capacity()) Flush();
  if (size > buffer_.capacity()) {
    buffer_.assign(bytes, bytes + size);
    Flush();
  } else {
    buffer_.insert(buffer_.end(), bytes, bytes + size);
  }
  size_ += size;
}

void AtomicFileStream::WriteAt(std::uint64_t offset, const void* data, std::size_t size) {
  if (fd_ < 0) throw Error(FileErrorMessage(path_, "written after it was committed or failed"));
  if (offset + size > size_) {
    throw Error(FileErrorMessage(path_, offset, "overwrite beyond the bytes written"));
  }
  Flush();
  std::size_t written = 0;
  while (written < size) {
    const ssize_t n = ::pwrite(fd_, static_cast<const char*>(data) + written, size - written,
                               static_cast<off_t>(offset + written));
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail("cannot write: ");
    }
    written += static_cast<std::size_t>(n);
  }
}

void AtomicFileStream::Commit() {
  if (fd_ < 0) throw Error(FileErrorMessage(path_, "committed twice or after a failure"));
  Flush();
  if (::fsync(fd_) != 0) Fail("cannot flush: ");
  if (::close(fd_) != 0) {
    fd_ = -1;
    const std::string reason = std::strerror(errno);
    ::unlink(temp_path_.c_str());
    ReleasePending(slot_);
    throw Error(FileErrorMessage(path_, "cannot flush: " + reason));
  }
  fd_ = -1;
  const InterruptsHeld held;
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(temp_path_.c_str());
    ReleasePending(slot_);
    throw Error(FileErrorMessage(path_, "cannot replace: " + reason));
  }
  ReleasePending(slot_);
}

void RemoveStagedFilesFromSignalHandler() {
  for (PendingFile& f : g_pending) {
    if (f.ready.load()) ::unlink(f.path);
  }
}

std::string ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(FileErrorMessage(path, "cannot open for reading"));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw Error(FileErrorMessage(path, "read error"));
  return buffer.str();
}

}  // namespace boresight
