// `uuvmpc review SCENARIO [--controller C] [--json]`: the design check of a model-based
// controller and its estimator (study/review.hpp).
#include <memory>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/review_report.hpp"
#include "uuvmpc/io/scenario_file.hpp"
#include "uuvmpc/study/review.hpp"

namespace uuvmpc::app {

void add_review_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "review", "Design check of a controller and its estimator: closed-loop poles, the thrust noise the declared "
                "sensors cause, margins, the MPC's horizon and QP conditioning, warnings");
  struct Options {
    std::string scenario, controller;
    bool json = false;
    ScenarioOptions scenario_options;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("SCENARIO", o->scenario, "scenario file (TOML), e.g. scenarios/hover.toml")->required();
  add_scenario_options(*cmd, o->scenario_options);
  // Help and check agree: only the model-based controllers are choices; pid and fuzzy-pid are
  // refused with the reason (they have no model and no estimator to review).
  const CLI::Validator model_based(
      [](std::string& name) -> std::string {
        if (name == "mpc" || name == "lqr") return {};
        if (name == "pid" || name == "fuzzy-pid") {
          return fmt::format("\"{}\" has neither a model nor an estimator to review (use mpc or lqr)", name);
        }
        return fmt::format("must be mpc or lqr (got \"{}\")", name);
      },
      "{mpc,lqr}");
  cmd->add_option("--controller", o->controller, "mpc | lqr (default: the scenario's, which must be one of them)")
      ->check(model_based);
  cmd->add_flag("--json", o->json, "print the review as JSON");
  cmd->callback([o] {
    const Scenario sc = io::load_scenario(o->scenario, scenario_overrides(o->scenario_options));
    const std::string controller = o->controller.empty() ? sc.controller : o->controller;
    ReviewResult r;
    try {
      r = review_controller(sc, controller);
    } catch (const SettingError& e) {
      if (e.key() == "controller") {
        // The scenario's controller (no --controller given): name the file's key and the option.
        throw io::ConfigError(fmt::format("{}: key 'controller': review looks at a model-based controller and its "
                                          "estimator; \"{}\" has neither (give --controller mpc or --controller lqr)",
                                          sc.file, controller));
      }
      throw io::ConfigError(fmt::format("{}: {}", sc.file, e.what()));
    }
    if (o->json) {
      fmt::print("{}\n", io::review_to_json(r).dump(2));
    } else {
      fmt::print("{}", io::format_review(r));
    }
  });
}

}  // namespace uuvmpc::app
