// Faults during `boresight calibrate` on the demo flight: SIGTERM / SIGINT at each stage, and a
// full disk when the outputs are written. Each leaves the previous calibration.yaml and report
// exactly as they were and no partial or temporary file, with a non-zero exit.
// `boresight export` of the same flight: complete, interrupted (SIGINT) and killed (SIGKILL),
// never a partial file under a line's name.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> FilesIn(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// A running `boresight` with its stderr read through a pipe.
class CliProcess {
 public:
  // file_size_limit > 0: the child may write no larger file (write() fails with EFBIG, as on a
  // full disk; SIGXFSZ is ignored).
  explicit CliProcess(const std::vector<std::string>& arguments, rlim_t file_size_limit = 0) {
    int fds[2];
    if (::pipe(fds) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], STDERR_FILENO);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, STDOUT_FILENO);
      ::close(fds[0]);
      if (file_size_limit > 0) {
        ::signal(SIGXFSZ, SIG_IGN);
        const rlimit limit{file_size_limit, file_size_limit};
        ::setrlimit(RLIMIT_FSIZE, &limit);
      }
      std::vector<char*> argv;
      argv.push_back(const_cast<char*>(BORESIGHT_CLI));
      for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(BORESIGHT_CLI, argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    stderr_fd_ = fds[0];
  }
  ~CliProcess() {
    if (pid_ > 0 && exit_code_ == kRunning) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (stderr_fd_ >= 0) ::close(stderr_fd_);
  }

  // Reads stderr until it contains `text` (true) or the process ends or `seconds` pass.
  bool WaitForOutput(const std::string& text, double seconds) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
    while (output_.find(text) == std::string::npos) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      if (left.count() <= 0 || !ReadSome(static_cast<int>(left.count()))) return false;
    }
    return true;
  }

  // Waits for the exit (reading the rest of stderr); returns the exit code, 128 + signal when
  // killed by one, -1 after `seconds`.
  int Wait(double seconds) {
    if (exit_code_ != kRunning) return exit_code_;
    const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
    while (Clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        while (ReadSome(0)) {
        }
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return exit_code_;
      }
      ReadSome(100);
    }
    return -1;
  }

  void Signal(int signal_number) const { ::kill(pid_, signal_number); }
  void ReadAvailable() { ReadSome(0); }
  // True once the process has ended (it is then reaped; Wait returns its code).
  bool Exited() {
    if (exit_code_ != kRunning) return true;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) != pid_) return false;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return true;
  }
  const std::string& output() const { return output_; }

 private:
  static constexpr int kRunning = -1000;
  // Appends what stderr has within `timeout_ms`; false at its end or on timeout.
  bool ReadSome(int timeout_ms) {
    pollfd p{stderr_fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    char buffer[4096];
    const ssize_t n = ::read(stderr_fd_, buffer, sizeof buffer);
    if (n <= 0) return false;
    output_.append(buffer, static_cast<std::size_t>(n));
    return true;
  }

  pid_t pid_ = -1;
  int stderr_fd_ = -1;
  int exit_code_ = kRunning;
  std::string output_;
};

class CliInterruptTest : public ::testing::Test {
 protected:
  // The demo flight, simulated once for the suite (seed 1).
  static void SetUpTestSuite() {
    flight_ = fs::absolute("demo_flight");
    if (fs::exists(flight_ / "flight.yaml")) return;
    CliProcess simulate(
        {"simulate", "--scenario", "demo", "--seed", "1", "--out", flight_.string()});
    ASSERT_EQ(simulate.Wait(120), 0) << simulate.output();
  }

  void SetUp() override {
    folder_ = fs::absolute(std::string("interrupt_") +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    std::ofstream(folder_ / "calibration.yaml") << "previous calibration\n";
    std::ofstream(folder_ / "report.json") << "{\"previous\": \"report\"}\n";
  }

  // Decimated so that every stage comes within seconds; the faults do not depend on the data.
  std::vector<std::string> CalibrateArguments() const {
    return {"calibrate",    (flight_ / "flight.yaml").string(),
            "--out",        (folder_ / "calibration.yaml").string(),
            "--report",     (folder_ / "report.json").string(),
            "--decimation", "8",
            "--set",        "max_outer_iterations=2"};
  }

  void ExpectPreviousOutputsUntouched() const {
    EXPECT_EQ(ReadFile(folder_ / "calibration.yaml"), "previous calibration\n");
    EXPECT_EQ(ReadFile(folder_ / "report.json"), "{\"previous\": \"report\"}\n");
    EXPECT_EQ(FilesIn(folder_), (std::vector<std::string>{"calibration.yaml", "report.json"}));
  }

  // Signals the run once its stderr shows `stage`; it must stop within 30 s of the signal.
  void InterruptAt(const std::string& stage, int signal_number, const std::string& name) {
    CliProcess run(CalibrateArguments());
    ASSERT_TRUE(run.WaitForOutput(stage, 240)) << run.output();
    const auto signalled = Clock::now();
    run.Signal(signal_number);
    EXPECT_EQ(run.Wait(30), 128 + signal_number) << run.output();
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - signalled).count(), 30.0);
    EXPECT_THAT(run.output(), HasSubstr("stopped by " + name));
    EXPECT_THAT(run.output(), HasSubstr("nothing was written"));
    ExpectPreviousOutputsUntouched();
  }

  static fs::path flight_;
  fs::path folder_;
};

fs::path CliInterruptTest::flight_;

TEST_F(CliInterruptTest, SigtermWhileReadingTheLidarLeavesThePreviousOutputs) {
  InterruptAt("reading lidar.pcap", SIGTERM, "SIGTERM");
}

TEST_F(CliInterruptTest, SigtermWhileDetectingPlanesLeavesThePreviousOutputs) {
  InterruptAt("detecting planes", SIGTERM, "SIGTERM");
}

TEST_F(CliInterruptTest, CtrlCWhileSolvingLeavesThePreviousOutputs) {
  InterruptAt("solving", SIGINT, "SIGINT");
}

TEST_F(CliInterruptTest, AFullDiskAtTheEndLeavesThePreviousOutputs) {
  // 2 KiB: the calibration file is larger, so its write fails as on a full disk.
  CliProcess run(CalibrateArguments(), 2048);
  EXPECT_EQ(run.Wait(300), 1) << run.output();
  EXPECT_THAT(run.output(), HasSubstr("cannot write: File too large"));
  ExpectPreviousOutputsUntouched();
}

// A LAS 1.4 file is complete when its size is the header's point data offset plus the
// announced records (ASPRS LAS 1.4: offset at byte 96, record length at 105, count at 247).
bool IsCompleteLas(const fs::path& path, std::uint64_t* points) {
  const std::string bytes = ReadFile(path);
  if (bytes.size() < 375 || bytes.compare(0, 4, "LASF") != 0) return false;
  std::uint32_t offset;
  std::uint16_t length;
  std::memcpy(&offset, bytes.data() + 96, 4);
  std::memcpy(&length, bytes.data() + 105, 2);
  std::memcpy(points, bytes.data() + 247, 8);
  return *points > 0 && bytes.size() == offset + *points * length;
}

// A real calibration of the demo flight, seed 1 (the fuzz corpus keeps it).
const std::string kDemoCalibration =
    std::string(BORESIGHT_REAL_DATA_DIR) + "/../../fuzz/corpus/calibration_yaml/demo_seed1.yaml";

std::vector<std::string> ExportArguments(const fs::path& flight, const fs::path& out) {
  return {"export",        (flight / "flight.yaml").string(),
          "--calibration", kDemoCalibration,
          "--out",         out.string()};
}

TEST_F(CliInterruptTest, ExportWritesOneCompleteLasFilePerLine) {
  CliProcess run(ExportArguments(flight_, folder_ / "export"));
  EXPECT_EQ(run.Wait(120), 0) << run.output();
  EXPECT_THAT(run.output(), HasSubstr("reading lidar.pcap"));  // progress
  std::vector<std::string> files = FilesIn(folder_ / "export");
  EXPECT_EQ(files,
            (std::vector<std::string>{"line_00.las", "line_01.las", "line_02.las", "line_03.las"}));
  for (const std::string& name : files) {
    std::uint64_t points = 0;
    EXPECT_TRUE(IsCompleteLas(folder_ / "export" / name, &points)) << name;
    EXPECT_GT(points, 100000u) << name;
  }
}

// SIGINT while reading: exit 130, the lines finished before are whole files, nothing else.
TEST_F(CliInterruptTest, InterruptedExportLeavesOnlyCompleteFiles) {
  CliProcess run(ExportArguments(flight_, folder_ / "export"));
  ASSERT_TRUE(run.WaitForOutput("reading lidar.pcap (", 60)) << run.output();
  run.Signal(SIGINT);
  EXPECT_EQ(run.Wait(30), 128 + SIGINT) << run.output();
  EXPECT_THAT(run.output(), HasSubstr("stopped by SIGINT"));
  for (const std::string& name : FilesIn(folder_ / "export")) {
    std::uint64_t points = 0;
    EXPECT_NE(name.front(), '.') << "temporary file left: " << name;
    EXPECT_TRUE(IsCompleteLas(folder_ / "export" / name, &points)) << name;
  }
}

// SIGKILL half-way (no handler runs): once a line is complete and the next one's temporary
// file is being written. Whatever carries a line's name is complete; the hidden temporary file
// is all that the kill leaves of the line it interrupted.
TEST_F(CliInterruptTest, KilledExportLeavesNoPartialFile) {
  const fs::path out = folder_ / "export";
  CliProcess run(ExportArguments(flight_, out));
  const auto deadline = Clock::now() + std::chrono::seconds(120);
  bool killed_mid_line = false;
  while (Clock::now() < deadline && !run.Exited()) {
    bool named = false, temporary = false;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(out, ec)) {
      const std::string name = entry.path().filename().string();
      (name.front() == '.' ? temporary : named) = true;
    }
    if (named && temporary) {
      run.Signal(SIGKILL);
      killed_mid_line = true;
      break;
    }
    run.ReadAvailable();  // keeps the pipe from filling
    ::usleep(1000);
  }
  ASSERT_TRUE(killed_mid_line) << "the export ended before a second line was being written\n"
                               << run.output();
  EXPECT_EQ(run.Wait(30), 128 + SIGKILL);
  std::size_t complete = 0, temporary = 0;
  for (const std::string& name : FilesIn(out)) {
    if (name.front() == '.') {
      ++temporary;
      continue;
    }
    std::uint64_t points = 0;
    EXPECT_TRUE(IsCompleteLas(out / name, &points)) << name;
    ++complete;
  }
  EXPECT_GE(complete, 1u);
  EXPECT_LT(complete, 4u);
  EXPECT_LE(temporary, 1u);
}

TEST_F(CliInterruptTest, ExportRefusesAnUnsupportedCrs) {
  std::vector<std::string> arguments = ExportArguments(flight_, folder_ / "export");
  arguments.push_back("--crs");
  arguments.push_back("EPSG:26911");
  CliProcess run(arguments);
  EXPECT_EQ(run.Wait(60), 1) << run.output();
  EXPECT_THAT(run.output(), HasSubstr("EPSG:26911 is not supported"));
  EXPECT_FALSE(fs::exists(folder_ / "export"));
}

}  // namespace
