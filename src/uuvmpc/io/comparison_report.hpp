#pragma once
// What `uuvmpc compare` writes beyond its summary table: the step metrics of every step leg and
// the rejection of every disturbance, controller by controller, as Markdown (comparison.md) and
// JSON (comparison.json). Definitions: docs/metrics.md.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "uuvmpc/study/experiment.hpp"

namespace uuvmpc::io {

/// One row per step leg, output that steps there and run: overshoot, rise, settling, steady-state
/// error, the band and the anticipation's start; "" when no run has a step leg.
std::string step_legs_markdown(const std::vector<ExperimentResult>& runs);
/// One table per event (ExperimentResult::disturbances): per output and run, the error at the
/// onset, the peak error and when, the recovery time; "" when the scenario has no event.
std::string disturbances_markdown(const std::vector<ExperimentResult>& runs);

/// comparison.json "step_legs": {units, legs: [{leg, start_s, end_s, target, runs: {controller:
/// {steps (as metrics.json's legs[].steps), anticipation}}}]}.
nlohmann::json step_legs_json(const std::vector<ExperimentResult>& runs);
/// comparison.json "disturbances": {units, window, events: [{time_s, end_s, kind, description,
/// runs: {controller: [per output, as metrics.json's disturbances.events[].outputs]}}]}.
nlohmann::json disturbances_json(const std::vector<ExperimentResult>& runs);

}  // namespace uuvmpc::io
