// mineloop: the command-line front end. Parses options, runs stages, writes files, and turns
// bad input into a message and exit code 2.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <map>
#include <optional>

#include "apps/commands.hpp"
#include "apps/scenario.hpp"
#include "common/error.hpp"

namespace {

struct Common {
  std::string scenario;
  std::string out_dir;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;
};

void addCommon(CLI::App* cmd, Common& c) {
  cmd->add_option("scenario", c.scenario, "Scenario YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", c.out_dir, "Output directory")->required();
  cmd->add_option("--seed", c.seed, "Override the scenario's seed");
  cmd->add_option("--set", c.sets, "Override a scenario key: --set key.path=value (repeatable)")
      ->allow_extra_args(false);
}

int generate(const Common& c) {
  using namespace mineloop::app;
  const Scenario scenario = loadScenarioFile(c.scenario, c.sets, c.seed);
  GenerateResult r = runGenerate(scenario);
  r.files.commit(c.out_dir);
  const auto& t = r.mine.topology;
  std::map<int, int> by_degree;
  for (const auto& j : t.junctions) by_degree[j.degree]++;
  std::cout << "generated '" << scenario.name << "' (seed " << scenario.seed << "): "
            << r.mine.plan.pillars.size() << " pillars, " << t.junctions.size() << " junctions (";
  bool first = true;
  for (auto [d, n] : by_degree) {
    std::cout << (first ? "" : ", ") << n << " of degree " << d;
    first = false;
  }
  std::cout << "), " << t.bends.size() << " bends, " << t.dead_ends.size() << " dead ends, "
            << t.cycles << " cycles; mesh " << r.mine.mesh.triangles.size() << " triangles\n";
  std::cout << "timing [s]: " << r.timing.dump() << "\n";
  std::cout << "wrote " << c.out_dir << "/{scenario.resolved.yaml, plan.json, mine.ply, map.png, "
            << "summary.json}\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mineloop: synthetic room-and-pillar mines with exact loop closures, for "
               "testing topological global localization"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mineloop 0.1.0");

  Common gen, run;
  CLI::App* cmd_generate = app.add_subcommand(
      "generate", "Generate a mine: plan, truth topology (GVD), mesh and map picture");
  addCommon(cmd_generate, gen);
  CLI::App* cmd_run =
      app.add_subcommand("run", "Run every stage that exists (today: generation) on a scenario");
  addCommon(cmd_run, run);
  CLI::App* cmd_schema =
      app.add_subcommand("schema", "Print every scenario key with type, unit, default and range");
  bool markdown = false;
  cmd_schema->add_flag("--markdown", markdown, "As the Markdown table of scenarios/README.md");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }

  try {
    if (*cmd_generate) return generate(gen);
    if (*cmd_run) return generate(run);
    if (*cmd_schema) {
      if (markdown) {
        std::cout << mineloop::app::schemaMarkdown();
      } else {
        for (const auto& p : mineloop::app::scenarioSchema()) {
          std::cout << p.key << " (" << p.type << (p.unit.empty() ? "" : ", " + p.unit)
                    << ") default " << p.default_value << ", allowed " << p.range << ": "
                    << p.description << "\n";
        }
      }
      return 0;
    }
  } catch (const mineloop::InputError& e) {
    std::cerr << "mineloop: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "mineloop: internal error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
