// `boresight options`: the Markdown is docs/options.md exactly, the YAML reads back as the
// defaults.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "core/pipeline/pipeline.h"

namespace boresight {
namespace {

using ::testing::HasSubstr;

struct CliRun {
  int exit_code = -1;
  std::string out;  // stdout only
};

CliRun RunCli(const std::string& arguments) {
  CliRun run;
  const std::string command = std::string(BORESIGHT_CLI) + " " + arguments + " 2>/dev/null";
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) run.out.append(buffer, n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

TEST(CliOptions, MarkdownIsTheCommittedDocsFile) {
  const CliRun run = RunCli("options --markdown");
  ASSERT_EQ(run.exit_code, 0);
  std::ifstream in(std::string(BORESIGHT_SOURCE_DIR) + "/docs/options.md", std::ios::binary);
  std::stringstream file;
  file << in.rdbuf();
  EXPECT_EQ(run.out, file.str())
      << "regenerate with `boresight options --markdown > docs/options.md`";
}

TEST(CliOptions, YamlReadsBackAsTheDefaults) {
  const CliRun run = RunCli("options");
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_THAT(run.out, HasSubstr("# unit: m, default: 0.07\n  distance_threshold_m: "));
  const PipelineOptions back = PipelineOptionsFromYaml(run.out, "boresight options");
  const PipelineOptions defaults;
  for (const std::string& key : PipelineOptionKeys()) {
    EXPECT_EQ(GetPipelineOption(back, key), GetPipelineOption(defaults, key)) << key;
  }
}

}  // namespace
}  // namespace boresight
