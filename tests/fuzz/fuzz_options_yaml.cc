// libFuzzer target: the pipeline options file (PipelineOptionsFromYaml, then Check and the
// YAML writer on what was accepted).
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/pipeline/pipeline.h"
#include "core/util/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const boresight::PipelineOptions options =
        boresight::PipelineOptionsFromYaml(text, "options.yaml");
    options.Check();
    (void)boresight::PipelineOptionsToYaml(options);
  } catch (const boresight::Error&) {
  }
  return 0;
}
