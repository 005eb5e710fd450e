#pragma once
// Campaigns: one base scenario run many times with sampled or swept settings, by every named
// controller, on every core (docs/campaigns.md; io/campaign_file.hpp reads the file).
//
// A campaign has `runs` samples and a full-factorial grid of G combinations (G = 1 without
// grid keys): run i (0 <= i < runs * G) is sample s = i / G with grid combination g = i % G, so
// every grid combination is run with every sampled set of values. Run i's values depend only on
// (seed, s, the key) and g: each random key draws from its own counter-based stream,
// SplitMix64(seed, s, FNV-1a(key)), so neither the number of threads, nor shards, nor adding or
// removing another key changes them.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "uuvmpc/study/experiment.hpp"
#include "uuvmpc/study/scenario.hpp"

namespace uuvmpc {

/// A value a campaign gives a scenario key, as a TOML value: boolean, integer, float, string or
/// an array of numbers.
struct ParameterValue {
  std::variant<bool, long long, double, std::string, std::vector<double>> v;

  /// The value as a TOML literal: "0.5", "3", "true", "\"hildreth\"", "[0.1, 0.0, 0.0]". Floats
  /// are written in their shortest round-trip form, always with a '.' or an exponent (so that
  /// the literal reads back as the same float, never as an integer).
  [[nodiscard]] std::string literal() const;
  /// The value as a number (booleans 0/1), for statistics and figures; nullopt for strings and arrays.
  [[nodiscard]] std::optional<double> number() const;
  bool operator==(const ParameterValue&) const = default;
};

/// A float as a TOML literal (see ParameterValue::literal).
std::string float_literal(double x);

enum class DistributionKind {
  kUniform,  ///< uniform(lo, hi): continuous on [lo, hi)
  kNormal,   ///< normal(mean, sd) or normal(mean, sd, lo, hi): truncated to [lo, hi] by rejection
  kInteger,  ///< integer(lo, hi): every integer of [lo, hi] equally likely
  kChoice,   ///< choice(v1, v2, ...): one of the values, equally likely
  kGrid,     ///< grid(v1, v2, ...): every value, for every sample (full factorial)
};

struct Distribution {
  DistributionKind kind = DistributionKind::kUniform;
  double a = 0.0, b = 0.0;         ///< uniform/integer: lo, hi; normal: mean, sd
  std::optional<double> lo, hi;    ///< normal: truncation bounds (both or neither)
  std::vector<ParameterValue> values;  ///< choice, grid
  std::string text;                ///< as written ("uniform(0.5, 1.5)")

  /// Throws SettingError (key "") for lo >= hi, sd <= 0, an empty value list, a truncation
  /// interval that holds less than 0.1 % of the normal distribution, non-finite numbers.
  void validate() const;
};

/// Probability that normal(mean, sd) falls in [lo, hi].
double normal_probability(double mean, double sd, double lo, double hi);

struct VariedKey {
  std::string key;           ///< as written: "plant.scale.mass", "disturbance.current[0]"
  std::string path;          ///< the scenario key: "plant.scale.mass", "disturbance.current"
  std::optional<int> index;  ///< the array element a key "path[i]" changes
  Distribution distribution;
};

/// A scenario key and the value a run gives it.
using Override = std::pair<std::string, ParameterValue>;

struct CampaignDefinition {
  std::string file;                      ///< the campaign file ("" when built in code)
  std::string scenario;                  ///< the base scenario's path (resolved)
  std::vector<std::string> controllers;  ///< names as make_controller takes them
  long long runs = 1;                    ///< samples (each run with every grid combination)
  std::uint64_t seed = 0;
  std::vector<VariedKey> vary;
  std::vector<Override> set;             ///< fixed overrides of every run
  /// For keys "path[i]": the whole array the element belongs to (from `set` or the scenario).
  std::map<std::string, std::vector<double>> base_arrays;

  /// Product of the grid keys' value counts (1 without grid keys).
  [[nodiscard]] long long grid_size() const;
  /// runs * grid_size().
  [[nodiscard]] long long total_runs() const;
  /// Throws SettingError naming the key ("runs", "controllers", "vary.<key>").
  void validate() const;
};

/// The values of one run.
struct RunPoint {
  long long run = 0, sample = 0, grid = 0;
  std::vector<ParameterValue> values;  ///< one per varied key, in CampaignDefinition::vary order
};

/// Run `run`'s values (0 <= run < total_runs()).
RunPoint campaign_point(const CampaignDefinition& def, long long run);

/// The scenario overrides of a run: `set`, then each varied key (an indexed key replaces its
/// element of the whole array, so the override is the array). This is what the run is loaded
/// with and what `uuvmpc run --set` is given to repeat it.
std::vector<Override> run_overrides(const CampaignDefinition& def, const std::vector<ParameterValue>& values);

/// The I-th of N slices (1 <= index <= count) of a campaign's runs.
struct ShardSpec {
  long long index = 1, count = 1;
};

/// The runs [first, end) of a shard: contiguous slices, floor((I-1) T / N) to floor(I T / N).
std::pair<long long, long long> shard_range(long long total_runs, const ShardSpec& shard);

// --- results ---------------------------------------------------------------------------------

/// Why a run counts as a failure (tokens of runs.csv's `reasons` column).
inline constexpr const char* kReasonRejected = "rejected";           ///< the run's settings were refused
inline constexpr const char* kReasonError = "error";                 ///< the run stopped (e.g. non-finite state)
inline constexpr const char* kReasonNotSettled = "not_settled";      ///< an evaluated output has no settling time
inline constexpr const char* kReasonLimitCycle = "limit_cycle";      ///< an evaluated output has a limit cycle
inline constexpr const char* kReasonViolation = "limit_violation";   ///< a thrust beyond the limits
inline constexpr const char* kReasonNotOk = "not_ok_majority";       ///< fewer than half of the steps ok
inline const std::vector<std::string> kFailureReasons = {kReasonRejected, kReasonError, kReasonNotSettled,
                                                         kReasonLimitCycle, kReasonViolation, kReasonNotOk};

/// One row of runs.csv: one run with one controller.
struct CampaignRow {
  long long run = 0, sample = 0, grid = 0;
  std::string controller;
  std::vector<std::string> parameters;  ///< literals, one per varied key
  std::vector<std::string> reasons;     ///< empty: the run passed
  std::string note;                     ///< message of a rejected or stopped run
  std::vector<std::optional<double>> metrics;  ///< by CampaignTable::metric_columns; nullopt: none
  [[nodiscard]] bool failed() const noexcept { return !reasons.empty(); }
};

struct CampaignTable {
  std::vector<std::string> parameter_keys;  ///< CampaignDefinition::vary keys
  bool has_grid = false;                    ///< runs.csv has sample and grid columns
  std::vector<std::string> metric_columns;
  std::vector<CampaignRow> rows;            ///< by run, then controller in the campaign's order

  /// Index of a metric column; nullopt if there is none of that name.
  [[nodiscard]] std::optional<std::size_t> column(const std::string& name) const;
};

/// The metric columns for runs evaluating `outputs` (indices into [xi eta zeta psi]): settled,
/// limit_cycle, violations, steps, one count per step status (status.ok, ...), per output
/// <o>.overshoot_pct, rise_time_s, settling_time_s, steady_state_error_pct, final_max_error_pct,
/// iae, swings, settling_band (the half-width the settling time and the swings used, m or rad),
/// then per DOF <T>.peak, <T>.effort, <T>.max_command_rate.
std::vector<std::string> campaign_metric_columns(const std::vector<int>& outputs);

/// The row of one finished experiment (metrics, flags and failure reasons).
CampaignRow campaign_row(const ExperimentResult& r, const std::vector<int>& outputs);

/// Builds the scenario of a run from its overrides (io: the base file read with them). Called
/// from several threads at once.
using ScenarioFactory = std::function<Scenario(const std::vector<Override>&)>;

/// Called after each finished run (from the worker that ran it, one call at a time) with the
/// number of runs done and the shard's total.
using CampaignProgress = std::function<void(long long done, long long total)>;

/// How many grid combinations run_campaign checks before it starts.
inline constexpr long long kCheckedGridCombinations = 256;

struct CampaignOptions {
  int jobs = 1;       ///< worker threads (>= 1)
  ShardSpec shard;
  CampaignProgress progress;
};

/// Runs the shard's runs with every controller on `jobs` threads, each pulling the next run
/// index from a shared counter; rows come back in run order whatever the thread count. Before
/// anything runs, the scenario of sample 0 with every grid combination (the first
/// kCheckedGridCombinations) is built and every
/// controller made from it, so that a bad key or value stops the campaign (the factory's
/// exception, or SettingError naming the key) instead of failing every run; later runs whose
/// sampled values are refused are rows with reason "rejected".
CampaignTable run_campaign(const CampaignDefinition& def, const ScenarioFactory& factory,
                           const CampaignOptions& options);

// --- summary -----------------------------------------------------------------------------------

/// Percentile p in [0, 1] of sorted values, linear interpolation between order statistics
/// (Hyndman and Fan's type 7, numpy's default): h = (n - 1) p, x[floor h] + (h - floor h)
/// (x[floor h + 1] - x[floor h]). Throws std::invalid_argument for no values.
double percentile_sorted(const std::vector<double>& sorted, double p);

struct MetricStats {
  std::string column;
  std::size_t n = 0;  ///< runs with a value (e.g. settled runs for settling_time_s)
  double p5 = 0, p50 = 0, p95 = 0, max = 0;
};

struct ControllerSummary {
  std::string controller;
  std::size_t runs = 0, failed = 0;
  std::vector<std::pair<std::string, std::size_t>> reasons;  ///< count per kFailureReasons entry
  std::vector<MetricStats> metrics;                          ///< per metric column with any value
  std::vector<std::size_t> failures;                         ///< indices into CampaignTable::rows
};

struct CampaignSummary {
  std::vector<ControllerSummary> controllers;
};

/// Per controller: runs, failures by reason, p5/p50/p95/max of every metric column.
CampaignSummary summarise_campaign(const CampaignTable& table, const std::vector<std::string>& controllers);

}  // namespace uuvmpc
