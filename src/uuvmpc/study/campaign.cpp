#include "uuvmpc/study/campaign.hpp"

#include <algorithm>
#include <atomic>
#include <iterator>
#include <numbers>
#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "uuvmpc/analysis/limit_cycle.hpp"
#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/study/controller_factory.hpp"

namespace uuvmpc {
namespace {

// SplitMix64 (Steele, Lea and Flood 2014; Vigna's constants): a bijective 64-bit mixer. A counter
// through it is a good stream of uniform 64-bit numbers, and mixing (seed, sample, key) through
// it gives every (sample, key) its own stream.
constexpr std::uint64_t splitmix64(std::uint64_t x) noexcept {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

// FNV-1a, 64 bit: the key's identity in the stream, so a key's values do not depend on the others.
std::uint64_t fnv1a(const std::string& s) noexcept {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001B3ULL;
  }
  return h;
}

/// Counter-based uniform numbers in [0, 1) for one (seed, sample, key).
class Stream {
 public:
  Stream(std::uint64_t seed, long long sample, const std::string& key)
      : state_(splitmix64(splitmix64(splitmix64(seed) ^ static_cast<std::uint64_t>(sample)) ^ fnv1a(key))) {}
  double uniform() noexcept {
    const std::uint64_t x = splitmix64(state_ + counter_++ * 0x9E3779B97F4A7C15ULL);
    return static_cast<double>(x >> 11) * 0x1.0p-53;  // 53 random bits
  }
  /// Standard normal (Box-Muller; both uniforms from this stream).
  double normal() noexcept {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::uint64_t state_;
  std::uint64_t counter_ = 0;
};

ParameterValue draw(const Distribution& d, Stream& s) {
  switch (d.kind) {
    case DistributionKind::kUniform:
      return {d.a + (d.b - d.a) * s.uniform()};
    case DistributionKind::kNormal: {
      if (!d.lo) return {d.a + d.b * s.normal()};
      // Rejection: validate() guarantees that at least 0.1 % of the mass is inside, so 10^6
      // tries fail with probability below e^-1000.
      for (int k = 0; k < 1000000; ++k) {
        const double x = d.a + d.b * s.normal();
        if (x >= *d.lo && x <= *d.hi) return {x};
      }
      return {std::clamp(d.a, *d.lo, *d.hi)};
    }
    case DistributionKind::kInteger: {
      const double span = d.b - d.a + 1.0;
      const auto k = static_cast<long long>(std::floor(s.uniform() * span));
      return {static_cast<long long>(d.a) + std::min(k, static_cast<long long>(span) - 1)};
    }
    case DistributionKind::kChoice: {
      const auto n = d.values.size();
      const auto k = static_cast<std::size_t>(std::floor(s.uniform() * static_cast<double>(n)));
      return d.values[std::min(k, n - 1)];
    }
    case DistributionKind::kGrid:
      break;
  }
  return {};
}

}  // namespace

std::string float_literal(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", x);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string ParameterValue::literal() const {
  struct Visitor {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(long long i) const { return fmt::format("{}", i); }
    std::string operator()(double x) const { return float_literal(x); }
    std::string operator()(const std::string& s) const {
      std::string q = "\"";
      for (char c : s) {
        if (c == '"' || c == '\\') q += '\\';
        q += c;
      }
      return q + "\"";
    }
    std::string operator()(const std::vector<double>& a) const {
      std::string s = "[";
      for (std::size_t i = 0; i < a.size(); ++i) s += (i ? ", " : "") + float_literal(a[i]);
      return s + "]";
    }
  };
  return std::visit(Visitor{}, v);
}

std::optional<double> ParameterValue::number() const {
  if (const auto* b = std::get_if<bool>(&v)) return *b ? 1.0 : 0.0;
  if (const auto* i = std::get_if<long long>(&v)) return static_cast<double>(*i);
  if (const auto* x = std::get_if<double>(&v)) return *x;
  return std::nullopt;
}

double normal_probability(double mean, double sd, double lo, double hi) {
  auto cdf = [&](double x) { return 0.5 * std::erfc(-(x - mean) / (sd * std::sqrt(2.0))); };
  return cdf(hi) - cdf(lo);
}

void Distribution::validate() const {
  auto fail = [&](const std::string& what) { throw SettingError("", fmt::format("{} in '{}'", what, text)); };
  for (double x : {a, b, lo.value_or(0.0), hi.value_or(0.0)}) {
    if (!std::isfinite(x)) fail("numbers must be finite");
  }
  switch (kind) {
    case DistributionKind::kUniform:
      if (!(a < b)) fail("uniform(lo, hi) needs lo < hi");
      break;
    case DistributionKind::kNormal:
      if (!(b > 0.0)) fail("normal(mean, sd) needs sd > 0");
      if (lo.has_value() != hi.has_value()) fail("normal(mean, sd, lo, hi) needs both bounds");
      if (lo) {
        if (!(*lo < *hi)) fail("normal(mean, sd, lo, hi) needs lo < hi");
        if (normal_probability(a, b, *lo, *hi) < 1e-3) {
          fail("the truncation interval [lo, hi] must hold at least 0.1 % of normal(mean, sd)");
        }
      }
      break;
    case DistributionKind::kInteger:
      if (a != std::floor(a) || b != std::floor(b) || !(a <= b) || std::abs(a) > 1e15 || std::abs(b) > 1e15) {
        fail("integer(lo, hi) needs integers lo <= hi");
      }
      break;
    case DistributionKind::kChoice:
    case DistributionKind::kGrid:
      if (values.empty()) fail("needs at least one value");
      break;
  }
}

long long CampaignDefinition::grid_size() const {
  long long g = 1;
  for (const VariedKey& k : vary) {
    if (k.distribution.kind == DistributionKind::kGrid) g *= static_cast<long long>(k.distribution.values.size());
  }
  return g;
}

long long CampaignDefinition::total_runs() const { return runs * grid_size(); }

void CampaignDefinition::validate() const {
  if (runs < 1 || runs > 100000000) throw SettingError("runs", fmt::format("must be an integer in [1, 100000000] (got {})", runs));
  if (controllers.empty()) throw SettingError("controllers", "must name at least one controller");
  for (std::size_t i = 0; i < controllers.size(); ++i) {
    if (std::find(kControllerNames.begin(), kControllerNames.end(), controllers[i]) == kControllerNames.end()) {
      throw SettingError(fmt::format("controllers[{}]", i),
                         fmt::format("must be one of {} (got '{}')", fmt::join(kControllerNames, ", "), controllers[i]));
    }
    if (std::find(controllers.begin(), controllers.begin() + static_cast<long>(i), controllers[i]) !=
        controllers.begin() + static_cast<long>(i)) {
      throw SettingError(fmt::format("controllers[{}]", i), fmt::format("'{}' is named twice", controllers[i]));
    }
  }
  long long g = 1;
  for (const VariedKey& k : vary) {
    try {
      k.distribution.validate();
    } catch (const SettingError& e) {
      throw SettingError(join_key("vary", k.key), e.problem());
    }
    if (k.distribution.kind == DistributionKind::kGrid) {
      g *= static_cast<long long>(k.distribution.values.size());
      if (g > 1000000) throw SettingError(join_key("vary", k.key), "the grid has more than 10^6 combinations");
    }
    if (k.index && !base_arrays.count(k.path)) {
      throw SettingError(join_key("vary", k.key), fmt::format("no array '{}' to change an element of", k.path));
    }
  }
  if (runs * g > 100000000) throw SettingError("runs", "runs times grid combinations must not exceed 10^8");
}

RunPoint campaign_point(const CampaignDefinition& def, long long run) {
  const long long G = def.grid_size();
  if (run < 0 || run >= def.total_runs()) throw std::out_of_range(fmt::format("campaign_point: run {} out of range", run));
  RunPoint p;
  p.run = run;
  p.sample = run / G;
  p.grid = run % G;
  p.values.resize(def.vary.size());
  // Mixed radix over the grid keys, the last one fastest.
  long long rest = p.grid;
  for (std::size_t k = def.vary.size(); k-- > 0;) {
    const Distribution& d = def.vary[k].distribution;
    if (d.kind != DistributionKind::kGrid) continue;
    const auto n = static_cast<long long>(d.values.size());
    p.values[k] = d.values[static_cast<std::size_t>(rest % n)];
    rest /= n;
  }
  for (std::size_t k = 0; k < def.vary.size(); ++k) {
    const Distribution& d = def.vary[k].distribution;
    if (d.kind == DistributionKind::kGrid) continue;
    Stream s(def.seed, p.sample, def.vary[k].key);
    p.values[k] = draw(d, s);
  }
  return p;
}

std::vector<Override> run_overrides(const CampaignDefinition& def, const std::vector<ParameterValue>& values) {
  std::vector<Override> out = def.set;
  auto find = [&](const std::string& key) {
    return std::find_if(out.begin(), out.end(), [&](const Override& o) { return o.first == key; });
  };
  for (std::size_t k = 0; k < def.vary.size() && k < values.size(); ++k) {
    const VariedKey& vk = def.vary[k];
    auto it = find(vk.path);
    if (!vk.index) {
      if (it != out.end()) it->second = values[k];
      else out.emplace_back(vk.path, values[k]);
      continue;
    }
    if (it == out.end()) {
      out.emplace_back(vk.path, ParameterValue{def.base_arrays.at(vk.path)});
      it = out.end() - 1;
    }
    auto* array = std::get_if<std::vector<double>>(&it->second.v);
    const std::optional<double> x = values[k].number();
    if (array != nullptr && x && *vk.index >= 0 && static_cast<std::size_t>(*vk.index) < array->size()) {
      (*array)[static_cast<std::size_t>(*vk.index)] = *x;
    }
  }
  return out;
}

std::pair<long long, long long> shard_range(long long total, const ShardSpec& shard) {
  if (shard.count < 1 || shard.index < 1 || shard.index > shard.count) {
    throw std::invalid_argument(fmt::format("shard {}/{}: needs 1 <= I <= N", shard.index, shard.count));
  }
  // 128-bit products would be safer; totals are capped at 10^8 and N at 10^6 by the callers.
  const long long first = (shard.index - 1) * total / shard.count;
  const long long end = shard.index * total / shard.count;
  return {first, end};
}

std::optional<std::size_t> CampaignTable::column(const std::string& name) const {
  const auto it = std::find(metric_columns.begin(), metric_columns.end(), name);
  if (it == metric_columns.end()) return std::nullopt;
  return static_cast<std::size_t>(it - metric_columns.begin());
}

namespace {
constexpr const char* kOutputMetricNames[] = {"overshoot_pct", "rise_time_s", "settling_time_s", "steady_state_error_pct",
                                              "final_max_error_pct", "iae", "swings", "settling_band"};
constexpr const char* kDofMetricNames[] = {"peak", "effort", "max_command_rate"};
}  // namespace

std::vector<std::string> campaign_metric_columns(const std::vector<int>& outputs) {
  std::vector<std::string> c = {"settled", "limit_cycle", "violations", "steps"};
  for (int s = 0; s < kStepStatusCount; ++s) c.push_back(fmt::format("status.{}", to_string(static_cast<StepStatus>(s))));
  for (int o : outputs) {
    for (const char* m : kOutputMetricNames) c.push_back(fmt::format("{}.{}", kOutputNames[o], m));
  }
  for (int i = 0; i < kDof; ++i) {
    for (const char* m : kDofMetricNames) c.push_back(fmt::format("{}.{}", kThrustNames[i], m));
  }
  return c;
}

CampaignRow campaign_row(const ExperimentResult& r, const std::vector<int>& outputs) {
  CampaignRow row;
  row.controller = r.controller;
  std::vector<std::optional<double>>& m = row.metrics;
  const std::vector<std::string> columns = campaign_metric_columns(outputs);
  m.assign(columns.size(), std::nullopt);
  bool settled = true, cycle = false;
  std::size_t c = 4 + kStepStatusCount;
  const auto& S = r.loop.samples;
  std::vector<double> t(S.size()), y(S.size());
  for (std::size_t k = 0; k < S.size(); ++k) t[k] = S[k].t;
  for (int o : outputs) {
    const auto it = std::find_if(r.outputs.begin(), r.outputs.end(), [&](const OutputMetrics& om) { return om.output == o; });
    if (it != r.outputs.end()) {
      const StepMetrics& sm = it->m;
      for (std::size_t k = 0; k < S.size(); ++k) y[k] = S[k].x[4 + o];
      const int swings = band_swings(t, y, it->y_ref, sm.band, sm.final_window_start_s);
      m[c + 0] = sm.overshoot_pct;
      m[c + 1] = sm.rise_time_s;
      m[c + 2] = sm.settling_time_s;
      m[c + 3] = sm.steady_state_error_pct;
      m[c + 4] = sm.final_max_error_pct;
      m[c + 5] = sm.iae;
      m[c + 6] = swings;
      m[c + 7] = sm.band;
      settled = settled && sm.settling_time_s.has_value();
      cycle = cycle || swings >= kLimitCycleMinSwings;
    }
    c += std::size(kOutputMetricNames);
  }
  for (int i = 0; i < kDof; ++i) {
    m[c++] = r.dof[i].peak_thrust;
    m[c++] = r.dof[i].effort;
    m[c++] = r.dof[i].max_command_rate;
  }
  int steps = 0;
  for (int s = 0; s < kStepStatusCount; ++s) {
    steps += r.loop.status_counts[s];
    m[4 + static_cast<std::size_t>(s)] = r.loop.status_counts[s];
  }
  const std::size_t violations = r.total_violations();
  m[0] = settled ? 1.0 : 0.0;
  m[1] = cycle ? 1.0 : 0.0;
  m[2] = static_cast<double>(violations);
  m[3] = steps;
  if (!settled) row.reasons.emplace_back(kReasonNotSettled);
  if (cycle) row.reasons.emplace_back(kReasonLimitCycle);
  if (violations > 0) row.reasons.emplace_back(kReasonViolation);
  if (2 * r.loop.count(StepStatus::kOk) < steps) row.reasons.emplace_back(kReasonNotOk);
  return row;
}

CampaignTable run_campaign(const CampaignDefinition& def, const ScenarioFactory& factory, const CampaignOptions& options) {
  def.validate();
  const std::pair<long long, long long> range = shard_range(def.total_runs(), options.shard);
  const long long first = range.first, end = range.second;
  const std::size_t nc = def.controllers.size();

  // The scenario of sample 0 with every grid combination (the first kCheckedGridCombinations),
  // and every controller made from it.
  std::vector<int> outputs;
  for (long long g = 0; g < std::min(def.grid_size(), kCheckedGridCombinations); ++g) {
    const RunPoint p = campaign_point(def, g);
    const Scenario sc = factory(run_overrides(def, p.values));
    if (g == 0) outputs = sc.evaluated_outputs;
    const auto model = std::make_shared<const VehicleModel>(sc.vehicle);
    for (const std::string& c : def.controllers) {
      try {
        (void)make_controller(c, sc, model);
      } catch (const SettingError& e) {
        throw SettingError(e.key(), fmt::format("{} (controller '{}' with the values of run {})", e.problem(), c, g));
      }
    }
  }

  CampaignTable table;
  for (const VariedKey& k : def.vary) table.parameter_keys.push_back(k.key);
  table.has_grid = def.grid_size() > 1;
  table.metric_columns = campaign_metric_columns(outputs);
  const auto n = static_cast<std::size_t>(end - first);
  table.rows.resize(n * nc);

  std::atomic<long long> next{first};
  std::atomic<bool> stop{false};
  std::mutex progress_mutex;
  long long done = 0;
  std::exception_ptr internal_error;

  auto run_one = [&](long long i) {
    const RunPoint p = campaign_point(def, i);
    std::vector<std::string> literals;
    for (const ParameterValue& v : p.values) literals.push_back(v.literal());
    CampaignRow* rows = &table.rows[static_cast<std::size_t>(i - first) * nc];
    auto fill = [&](CampaignRow& row, const std::string& controller) {
      row.run = p.run;
      row.sample = p.sample;
      row.grid = p.grid;
      row.controller = controller;
      row.parameters = literals;
    };
    auto reject = [&](CampaignRow& row, const char* reason, const std::string& note) {
      row.reasons = {reason};
      row.note = note;
      row.metrics.assign(table.metric_columns.size(), std::nullopt);
    };
    Scenario sc;
    try {
      sc = factory(run_overrides(def, p.values));
    } catch (const std::exception& e) {
      for (std::size_t c = 0; c < nc; ++c) {
        fill(rows[c], def.controllers[c]);
        reject(rows[c], kReasonRejected, e.what());
      }
      return;
    }
    for (std::size_t c = 0; c < nc; ++c) {
      const std::string& name = def.controllers[c];
      try {
        const ExperimentResult r = run_experiment(sc, name);
        rows[c] = campaign_row(r, outputs);
        fill(rows[c], name);
      } catch (const SettingError& e) {
        fill(rows[c], name);
        reject(rows[c], kReasonRejected, e.what());
      } catch (const std::invalid_argument& e) {  // e.g. the metrics of a non-finite state
        fill(rows[c], name);
        reject(rows[c], kReasonError, e.what());
      }
    }
  };

  auto worker = [&] {
    try {
      for (long long i = next++; i < end && !stop; i = next++) {
        run_one(i);
        if (options.progress) {
          std::lock_guard lock(progress_mutex);
          options.progress(++done, end - first);
        }
      }
    } catch (...) {
      std::lock_guard lock(progress_mutex);
      if (!internal_error) internal_error = std::current_exception();
      stop = true;
    }
  };
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(std::max<long long>(1, end - first))));
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  if (internal_error) std::rethrow_exception(internal_error);
  return table;
}

double percentile_sorted(const std::vector<double>& x, double p) {
  if (x.empty()) throw std::invalid_argument("percentile_sorted: no values");
  const double h = (static_cast<double>(x.size()) - 1.0) * std::clamp(p, 0.0, 1.0);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, x.size() - 1);
  return x[lo] + (h - static_cast<double>(lo)) * (x[hi] - x[lo]);
}

CampaignSummary summarise_campaign(const CampaignTable& table, const std::vector<std::string>& controllers) {
  CampaignSummary s;
  for (const std::string& name : controllers) {
    ControllerSummary cs;
    cs.controller = name;
    for (const std::string& r : kFailureReasons) cs.reasons.emplace_back(r, 0);
    std::vector<std::vector<double>> values(table.metric_columns.size());
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      const CampaignRow& row = table.rows[i];
      if (row.controller != name) continue;
      ++cs.runs;
      if (row.failed()) {
        ++cs.failed;
        cs.failures.push_back(i);
        for (const std::string& r : row.reasons) {
          for (auto& [reason, count] : cs.reasons) count += reason == r ? 1 : 0;
        }
      }
      for (std::size_t c = 0; c < values.size() && c < row.metrics.size(); ++c) {
        if (row.metrics[c]) values[c].push_back(*row.metrics[c]);
      }
    }
    for (std::size_t c = 0; c < values.size(); ++c) {
      std::vector<double>& v = values[c];
      if (v.empty()) continue;
      std::sort(v.begin(), v.end());
      cs.metrics.push_back({table.metric_columns[c], v.size(), percentile_sorted(v, 0.05), percentile_sorted(v, 0.5),
                            percentile_sorted(v, 0.95), v.back()});
    }
    s.controllers.push_back(std::move(cs));
  }
  return s;
}

}  // namespace uuvmpc
