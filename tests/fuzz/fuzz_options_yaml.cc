// libFuzzer target: the pipeline options file (PipelineOptionsFromYaml, then Check and the
// YAML writers on what was accepted). The commented YAML (with descriptions) must read back
// as the same options.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/pipeline/pipeline.h"
#include "core/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  boresight::PipelineOptions options;
  try {
    options = boresight::PipelineOptionsFromYaml(text, "options.yaml");
    options.Check();
    (void)boresight::PipelineOptionsToYaml(options);
  } catch (const boresight::Error&) {
    return 0;
  }
  const std::string commented = boresight::PipelineOptionsToYaml(options, true);
  const boresight::PipelineOptions back =
      boresight::PipelineOptionsFromYaml(commented, "commented options");  // throws: a bug
  for (const std::string& key : boresight::PipelineOptionKeys()) {
    if (boresight::GetPipelineOption(back, key) != boresight::GetPipelineOption(options, key)) {
      __builtin_trap();
    }
  }
  return 0;
}
