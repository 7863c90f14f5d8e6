#pragma once
// Runs the real `boresight` executable (BORESIGHT_CLI) for the CLI tests: its exit code, what
// it printed and how long it took.
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <string>

namespace boresight::testing {

struct CliRun {
  int exit_code = -1;  // -1 when it did not exit normally
  std::string output;  // stdout, and stderr unless kStdoutOnly
  double seconds = 0.0;
};

enum class CliOutput { kStdoutAndStderr, kStdoutOnly };

inline CliRun RunCli(const std::string& arguments, CliOutput what = CliOutput::kStdoutAndStderr) {
  const auto start = std::chrono::steady_clock::now();
  CliRun run;
  const std::string command = std::string(BORESIGHT_CLI) + " " + arguments +
                              (what == CliOutput::kStdoutOnly ? " 2>/dev/null" : " 2>&1");
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) run.output.append(buffer, n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return run;
}

}  // namespace boresight::testing
