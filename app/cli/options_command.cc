// `boresight options`: every pipeline option with its unit, default and description (the
// table in core/pipeline/option_docs.cc), as commented YAML or, with --markdown, as the
// Markdown of docs/options.md.
#include <iostream>
#include <memory>

#include "app/cli/commands.h"
#include "core/pipeline/pipeline.h"

namespace boresight::cli {

void AddOptionsCommand(CLI::App& app, int* exit_code) {
  auto* sub = app.add_subcommand(
      "options",
      "List every pipeline option (key, unit, default, description) and the fixed thresholds");
  auto markdown = std::make_shared<bool>(false);
  sub->add_flag("--markdown", *markdown,
                "print Markdown tables (docs/options.md) instead of the default options as "
                "commented YAML (a file for `calibrate --options`)");
  sub->callback([markdown, exit_code] {
    if (*markdown) {
      std::cout << PipelineOptionsMarkdown();
    } else {
      std::cout << PipelineOptionsToYaml(PipelineOptions(), /*with_descriptions=*/true);
    }
    *exit_code = 0;
  });
}

}  // namespace boresight::cli
