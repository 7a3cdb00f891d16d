// `tandemtune scenario`: print the default (or a file's effective) scenario as YAML, or the schema.
#include <iostream>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "commands.hpp"
#include "tandemtune/core/scenario_schema.hpp"
#include "tandemtune/core/scenario_yaml.hpp"

namespace tandemtune::cli {

Action RegisterScenarioCommand(CLI::App& app) {
  struct Options {
    std::optional<std::string> scenario, out;
    std::vector<std::string> sets;
    bool schema = false;
  };
  auto options = std::make_shared<Options>();
  CLI::App* cmd = app.add_subcommand(
      "scenario",
      "Print the scenario as YAML (the embedded default, or --scenario with --set applied)");
  cmd->add_option("--scenario", options->scenario, "Scenario YAML file to start from");
  cmd->add_option("--set", options->sets, "Override one parameter: key=value (repeatable)");
  cmd->add_flag("--schema", options->schema,
                "Print the schema (key, unit, default, range) as Markdown");
  cmd->add_option("--out", options->out, "Write to this file instead of standard output");
  return [options, cmd]() {
    if (!cmd->parsed()) return -1;
    const std::string text = options->schema
                                 ? SchemaMarkdown()
                                 : ScenarioToYaml(LoadScenario(options->scenario, options->sets));
    if (!options->out) {
      std::cout << text;
      return kExitOk;
    }
    IoPlan plan;
    if (options->scenario) plan.AddInput("--scenario", *options->scenario);
    plan.AddOutput("--out", *options->out);
    CheckPlan(plan);
    WriteOutput(*options->out, text);
    return kExitOk;
  };
}

}  // namespace tandemtune::cli
