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
#include "tests/app/cli_run.h"

namespace boresight {
namespace {

using boresight::testing::CliRun;
using boresight::testing::RunCli;

using ::testing::HasSubstr;

TEST(CliOptions, MarkdownIsTheCommittedDocsFile) {
  const CliRun run = RunCli("options --markdown", boresight::testing::CliOutput::kStdoutOnly);
  ASSERT_EQ(run.exit_code, 0);
  std::ifstream in(std::string(BORESIGHT_SOURCE_DIR) + "/docs/options.md", std::ios::binary);
  std::stringstream file;
  file << in.rdbuf();
  EXPECT_EQ(run.output, file.str())
      << "regenerate with `boresight options --markdown > docs/options.md`";
}

TEST(CliOptions, YamlReadsBackAsTheDefaults) {
  const CliRun run = RunCli("options", boresight::testing::CliOutput::kStdoutOnly);
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_THAT(run.output, HasSubstr("# unit: m, default: 0.07\n  distance_threshold_m: "));
  const PipelineOptions back = PipelineOptionsFromYaml(run.output, "boresight options");
  const PipelineOptions defaults;
  for (const std::string& key : PipelineOptionKeys()) {
    EXPECT_EQ(GetPipelineOption(back, key), GetPipelineOption(defaults, key)) << key;
  }
}

}  // namespace
}  // namespace boresight
