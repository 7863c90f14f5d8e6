// The options' documentation table: every key documented once, defaults read from the code,
// the commented YAML reads back, the fixed thresholds name where they live, and
// docs/options.md is what the code prints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "core/pipeline/pipeline.h"
#include "core/pipeline/pipeline_internal.h"
#include "core/util/error.h"

namespace boresight {
namespace {

std::string ReadSourceFile(const std::string& relative) {
  std::ifstream in(std::string(BORESIGHT_SOURCE_DIR) + "/" + relative, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(OptionDocs, EveryKeyHasAUnitADescriptionAndADefault) {
  const std::vector<std::string> keys = PipelineOptionKeys();
  const std::vector<PipelineOptionDoc> docs = PipelineOptionDocs();
  ASSERT_EQ(docs.size(), keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    EXPECT_EQ(docs[i].key, keys[i]);
    EXPECT_FALSE(docs[i].unit.empty()) << keys[i];
    EXPECT_FALSE(docs[i].description.empty()) << keys[i];
    EXPECT_FALSE(docs[i].default_value.empty()) << keys[i];
    EXPECT_TRUE(docs[i].where.empty()) << keys[i];
    EXPECT_EQ(docs[i].description.find('\n'), std::string::npos) << keys[i];
  }
}

TEST(OptionDocs, TableDocumentsExactlyTheOptionKeys) {
  std::vector<std::string> keys = PipelineOptionKeys();
  std::sort(keys.begin(), keys.end());
  EXPECT_EQ(std::set<std::string>(keys.begin(), keys.end()).size(), keys.size());
  EXPECT_EQ(DocumentedPipelineOptionKeys(), keys);
}

TEST(OptionDocs, DefaultsAreReadFromADefaultPipelineOptions) {
  const PipelineOptions defaults;
  for (const PipelineOptionDoc& doc : PipelineOptionDocs()) {
    const std::string exact = GetPipelineOption(defaults, doc.key);
    char* end = nullptr;
    const double value = std::strtod(exact.c_str(), &end);
    if (end != exact.c_str() && *end == '\0') {
      EXPECT_EQ(std::strtod(doc.default_value.c_str(), nullptr), value) << doc.key;
    } else {
      EXPECT_EQ(doc.default_value, exact) << doc.key;
    }
  }
  // Short forms, and PipelineOptions' own default (not SolverOptions').
  EXPECT_EQ(PipelineOptionDocOf("planes.distance_threshold_m").default_value, "0.07");
  EXPECT_EQ(PipelineOptionDocOf("solver.function_tolerance").default_value, "1e-10");
  EXPECT_EQ(PipelineOptionDocOf("solver.trajectory_correction").default_value, "true");
  EXPECT_EQ(PipelineOptionDocOf("planes.method").default_value, "RANSAC");
  EXPECT_EQ(PipelineOptionDocOf("solver.prior.z_m.sigma_m").unit, "m");
  EXPECT_EQ(PipelineOptionDocOf("solver.prior.time_offset_s.value_s").unit, "s");
  EXPECT_THROW(PipelineOptionDocOf("planes.nonsense"), Error);
}

TEST(OptionDocs, CommentedYamlReadsBackAndDescribesEveryKey) {
  PipelineOptions options;
  SetPipelineOption(&options, "planes.distance_threshold_m", "0.05");
  SetPipelineOption(&options, "planes.method", "msac");
  SetPipelineOption(&options, "solver.fixed.z_m", "true");
  SetPipelineOption(&options, "solver.prior.x_m.sigma_m", "0.02");
  SetPipelineOption(&options, "solver.prior.time_offset_s.value_s", "-0.001");
  SetPipelineOption(&options, "beam_groups", "2");
  const std::string yaml = PipelineOptionsToYaml(options, /*with_descriptions=*/true);
  const PipelineOptions back = PipelineOptionsFromYaml(yaml, "commented");
  for (const std::string& key : PipelineOptionKeys()) {
    EXPECT_EQ(GetPipelineOption(back, key), GetPipelineOption(options, key)) << key;
  }
  // The same mapping as without comments.
  const PipelineOptions plain = PipelineOptionsFromYaml(PipelineOptionsToYaml(options));
  for (const std::string& key : PipelineOptionKeys()) {
    EXPECT_EQ(GetPipelineOption(back, key), GetPipelineOption(plain, key)) << key;
  }
  std::istringstream lines(yaml);
  std::string line;
  std::size_t unit_lines = 0;
  while (std::getline(lines, line)) {
    EXPECT_LE(line.size(), 100u) << line;
    if (line.find("# unit: ") != std::string::npos) ++unit_lines;
  }
  EXPECT_EQ(unit_lines, PipelineOptionKeys().size());
  EXPECT_NE(yaml.find("# unit: m, default: 0.07\n  distance_threshold_m: 0.05\n"),
            std::string::npos)
      << yaml;
  EXPECT_NE(yaml.find("# A point this close to a candidate plane is one of its inliers"),
            std::string::npos);
}

TEST(OptionDocs, ShortestNumberTextReadsBackExactly) {
  using detail::ShortestNumberText;
  EXPECT_EQ(ShortestNumberText("0.070000000000000007"), "0.07");
  EXPECT_EQ(ShortestNumberText("2.0000000000000002e-05"), "2e-05");
  EXPECT_EQ(ShortestNumberText("0.10000000000000001"), "0.1");
  EXPECT_EQ(ShortestNumberText("0.30000000000000004"), "0.30000000000000004");  // 0.1 + 0.2
  EXPECT_EQ(ShortestNumberText("200"), "200");
  EXPECT_EQ(ShortestNumberText("1000000000000000000"), "1000000000000000000");  // an integer
  EXPECT_EQ(ShortestNumberText("RANSAC"), "RANSAC");
  EXPECT_EQ(ShortestNumberText("true"), "true");
}

TEST(OptionDocs, FixedThresholdsNameTheFileThatUsesThem) {
  const std::vector<PipelineOptionDoc> fixed = FixedThresholdDocs();
  ASSERT_GE(fixed.size(), 10u);
  const std::vector<std::string> keys = PipelineOptionKeys();
  for (const PipelineOptionDoc& doc : fixed) {
    EXPECT_FALSE(doc.unit.empty()) << doc.key;
    EXPECT_FALSE(doc.description.empty()) << doc.key;
    EXPECT_FALSE(doc.default_value.empty()) << doc.key;
    EXPECT_EQ(std::count(keys.begin(), keys.end(), doc.key), 0) << doc.key;
    const std::string source = ReadSourceFile(doc.where);
    ASSERT_FALSE(source.empty()) << doc.key << ": " << doc.where;
    EXPECT_NE(source.find(doc.key), std::string::npos) << doc.key << " is not in " << doc.where;
  }
  EXPECT_EQ(fixed.front().key, "kSettledMaxAngleChangeDeg");
  EXPECT_EQ(fixed.front().default_value, "0.05");
}

TEST(OptionDocs, DocsFileIsWhatTheCodePrints) {
  const std::string markdown = PipelineOptionsMarkdown();
  for (const PipelineOptionDoc& doc : PipelineOptionDocs()) {
    EXPECT_NE(markdown.find("| `" + doc.key + "` |"), std::string::npos) << doc.key;
  }
  EXPECT_EQ(ReadSourceFile("docs/options.md"), markdown)
      << "docs/options.md is out of date: regenerate it with "
         "`boresight options --markdown > docs/options.md`";
}

}  // namespace
}  // namespace boresight
