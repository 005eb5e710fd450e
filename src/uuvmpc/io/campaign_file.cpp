#include "uuvmpc/io/campaign_file.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/csv.hpp"
#include "uuvmpc/io/scenario_file.hpp"

namespace uuvmpc::io {
namespace fs = std::filesystem;
namespace {

constexpr const char* kAllowedDistributions =
    "uniform(lo, hi), normal(mean, sd), normal(mean, sd, lo, hi), integer(lo, hi), choice(v1, v2, ...), "
    "grid(v1, v2, ...)";

/// Splits at the commas outside quotes and brackets.
std::vector<std::string> split_args(std::string_view s) {
  std::vector<std::string> out;
  int depth = 0;
  bool in_string = false;
  std::string cur;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (in_string) {
      cur += c;
      if (c == '\\' && i + 1 < s.size()) cur += s[++i];
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    if (c == '[') ++depth;
    if (c == ']') --depth;
    if (c == ',' && depth == 0) {
      out.push_back(trim(cur));
      cur.clear();
      continue;
    }
    cur += c;
  }
  out.push_back(trim(cur));
  return out;
}

std::optional<double> to_double(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  double x = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::optional<long long> to_integer(std::string_view s) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  long long x = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), x);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return x;
}

double number_arg(const std::string& a, const std::string& text) {
  const std::string t = trim(a);
  std::string u = t;
  u.erase(std::remove(u.begin(), u.end(), '_'), u.end());
  if (auto x = to_double(u)) return *x;
  throw SettingError("", fmt::format("'{}' in '{}' is not a finite number", t, text));
}

/// A node of a [vary] or [set] table, flattened to dotted keys.
void flatten(const toml::table& t, const std::string& prefix, std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (auto&& [k, v] : t) {
    const std::string key = join_key(prefix, k.str());
    if (const toml::table* sub = v.as_table()) flatten(*sub, key, out);
    else out.emplace_back(key, &v);
  }
}

std::optional<ParameterValue> from_node(const toml::node& n) {
  if (auto b = n.value_exact<bool>()) return ParameterValue{*b};
  if (auto i = n.value_exact<int64_t>()) return ParameterValue{static_cast<long long>(*i)};
  if (auto d = n.value_exact<double>()) {
    if (!std::isfinite(*d)) return std::nullopt;
    return ParameterValue{*d};
  }
  if (auto s = n.value_exact<std::string>()) return ParameterValue{*s};
  if (const toml::array* a = n.as_array()) {
    std::vector<double> v;
    for (const auto& e : *a) {
      if (auto i = e.value_exact<int64_t>()) v.push_back(static_cast<double>(*i));
      else if (auto d = e.value_exact<double>(); d && std::isfinite(*d)) v.push_back(*d);
      else return std::nullopt;
    }
    return ParameterValue{v};
  }
  return std::nullopt;
}

/// "disturbance.current[2]" -> ("disturbance.current", 2).
std::pair<std::string, std::optional<int>> split_index(const std::string& key) {
  if (key.empty() || key.back() != ']') return {key, std::nullopt};
  const auto open = key.rfind('[');
  if (open == std::string::npos || open == 0) return {key, std::nullopt};
  const auto i = to_integer(std::string_view(key).substr(open + 1, key.size() - open - 2));
  if (!i || *i < 0 || *i > 1000) return {key, std::nullopt};
  return {key.substr(0, open), static_cast<int>(*i)};
}

const toml::node* find_dotted(const toml::table& root, const std::string& key) {
  const toml::table* t = &root;
  std::size_t start = 0;
  for (;;) {
    const auto dot = key.find('.', start);
    const std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    const toml::node* n = t->get(part);
    if (dot == std::string::npos || n == nullptr) return n;
    t = n->as_table();
    if (t == nullptr) return nullptr;
    start = dot + 1;
  }
}

/// The campaign key an error of the scenario reader or a controller is about: "vary.<key>" or
/// "set.<key>" when the error names a scenario key the campaign changes.
std::string campaign_key(const CampaignDefinition& def, const std::string& scenario_key) {
  for (const VariedKey& k : def.vary) {
    if (scenario_key == k.key || scenario_key == k.path || scenario_key.rfind(k.path + "[", 0) == 0) {
      return join_key("vary", k.key);
    }
  }
  for (const Override& o : def.set) {
    if (scenario_key == o.first || scenario_key.rfind(o.first + "[", 0) == 0 || scenario_key.rfind(o.first + ".", 0) == 0) {
      return join_key("set", o.first);
    }
  }
  return {};
}

}  // namespace

ParameterValue parse_literal(const std::string& text) {
  const std::string t = trim(text);
  if (t.empty()) throw SettingError("", "an empty value");
  if (t == "true") return {true};
  if (t == "false") return {false};
  if (t.front() == '"') {
    if (t.size() < 2 || t.back() != '"') throw SettingError("", fmt::format("unterminated string {}", t));
    std::string s;
    for (std::size_t i = 1; i + 1 < t.size(); ++i) {
      if (t[i] == '\\' && i + 2 < t.size()) ++i;
      else if (t[i] == '"') throw SettingError("", fmt::format("a stray quote in {}", t));
      s += t[i];
    }
    return {s};
  }
  if (t.front() == '[') {
    if (t.back() != ']') throw SettingError("", fmt::format("unterminated array {}", t));
    std::vector<double> v;
    const std::string inner = trim(std::string_view(t).substr(1, t.size() - 2));
    if (!inner.empty()) {
      for (const std::string& a : split_args(inner)) v.push_back(number_arg(a, t));
    }
    return {v};
  }
  std::string u = t;
  u.erase(std::remove(u.begin(), u.end(), '_'), u.end());
  if (u.find_first_of(".eEin") == std::string::npos) {
    if (auto i = to_integer(u)) return {*i};
  }
  if (auto x = to_double(u)) return {*x};
  throw SettingError("", fmt::format("'{}' is not a value (a number, \"string\", true, false or [numbers])", t));
}

Distribution parse_distribution(const std::string& text) {
  Distribution d;
  d.text = trim(text);
  const auto open = d.text.find('(');
  if (open == std::string::npos || d.text.back() != ')') {
    throw SettingError("", fmt::format("cannot read '{}': allowed: {}", d.text, kAllowedDistributions));
  }
  const std::string name = trim(std::string_view(d.text).substr(0, open));
  const std::string inner = d.text.substr(open + 1, d.text.size() - open - 2);
  const std::vector<std::string> args = trim(inner).empty() ? std::vector<std::string>{} : split_args(inner);
  auto count = [&](std::size_t lo, std::size_t hi, const char* form) {
    if (args.size() < lo || args.size() > hi) {
      throw SettingError("", fmt::format("'{}' needs {} (got {} arguments)", d.text, form, args.size()));
    }
  };
  if (name == "uniform") {
    d.kind = DistributionKind::kUniform;
    count(2, 2, "uniform(lo, hi)");
    d.a = number_arg(args[0], d.text);
    d.b = number_arg(args[1], d.text);
  } else if (name == "normal") {
    d.kind = DistributionKind::kNormal;
    if (args.size() == 3) count(5, 5, "normal(mean, sd) or normal(mean, sd, lo, hi)");
    count(2, 4, "normal(mean, sd) or normal(mean, sd, lo, hi)");
    d.a = number_arg(args[0], d.text);
    d.b = number_arg(args[1], d.text);
    if (args.size() == 4) {
      d.lo = number_arg(args[2], d.text);
      d.hi = number_arg(args[3], d.text);
    }
  } else if (name == "integer") {
    d.kind = DistributionKind::kInteger;
    count(2, 2, "integer(lo, hi)");
    d.a = number_arg(args[0], d.text);
    d.b = number_arg(args[1], d.text);
  } else if (name == "choice" || name == "grid") {
    d.kind = name == "choice" ? DistributionKind::kChoice : DistributionKind::kGrid;
    if (args.empty()) throw SettingError("", fmt::format("'{}' needs at least one value", d.text));
    for (const std::string& a : args) {
      try {
        d.values.push_back(parse_literal(a));
      } catch (const SettingError& e) {
        throw SettingError("", fmt::format("{} in '{}'", e.problem(), d.text));
      }
    }
  } else {
    const auto near = nearest_name(name, {"uniform", "normal", "integer", "choice", "grid"});
    throw SettingError("", fmt::format("unknown distribution '{}'{}; allowed: {}", name,
                                       near ? fmt::format(" (did you mean '{}'?)", *near) : std::string(),
                                       kAllowedDistributions));
  }
  d.validate();
  return d;
}

CampaignDefinition load_campaign(const std::string& path) {
  const toml::table root_table = parse_toml_file(path);
  TableReader root(root_table, path, "");
  root.declare({"scenario", "controllers", "runs", "seed", "set", "vary"});  // missing is not a typo of a neighbour
  CampaignDefinition def;
  def.file = path;
  const std::string scenario = root.string("scenario");
  const fs::path dir = fs::path(path).parent_path();
  def.scenario = (fs::path(scenario).is_absolute() ? fs::path(scenario) : dir / scenario).lexically_normal().string();
  if (std::error_code ec; !fs::is_regular_file(def.scenario, ec)) root.fail("scenario", fmt::format("{}: no such file", def.scenario));
  def.controllers = root.strings("controllers", kControllerNames);
  def.runs = root.integer("runs", 1, 100000000);
  def.seed = static_cast<std::uint64_t>(root.integer("seed", 0, std::numeric_limits<int64_t>::max()));

  auto flat = [&](const char* table) {
    std::vector<std::pair<std::string, const toml::node*>> out;
    if (root.has_declared(table)) {
      (void)root.table_if(table);  // marks it read; refuses a non-table
      flatten(*root_table.get_as<toml::table>(table), "", out);
    }
    return out;
  };
  for (const auto& [key, node] : flat("set")) {
    const auto v = from_node(*node);
    if (!v) {
      root.fail(join_key("set", key), "must be a boolean, integer, finite float, string or array of numbers");
    }
    def.set.emplace_back(key, *v);
  }
  for (const auto& [key, node] : flat("vary")) {
    VariedKey k;
    k.key = key;
    std::tie(k.path, k.index) = split_index(key);
    const auto text = node->value_exact<std::string>();
    if (!text) {
      root.fail(join_key("vary", key),
                fmt::format("must be a distribution string: {} (a fixed value goes into [set])", kAllowedDistributions));
    }
    try {
      k.distribution = parse_distribution(*text);
    } catch (const SettingError& e) {
      root.fail(join_key("vary", key), e.problem());
    }
    if (k.index) {
      if (std::any_of(def.vary.begin(), def.vary.end(), [&](const VariedKey& o) { return o.key == k.path; })) {
        root.fail(join_key("vary", key), fmt::format("'{}' is varied as a whole too", k.path));
      }
      if (k.distribution.kind == DistributionKind::kChoice || k.distribution.kind == DistributionKind::kGrid) {
        for (const ParameterValue& v : k.distribution.values) {
          if (!v.number() || std::holds_alternative<bool>(v.v)) root.fail(join_key("vary", key), "an array element must be a number");
        }
      }
    } else if (std::any_of(def.vary.begin(), def.vary.end(), [&k](const VariedKey& o) { return o.path == k.key && o.index; })) {
      root.fail(join_key("vary", key), "its elements are varied too");
    }
    def.vary.push_back(std::move(k));
  }
  root.finish();

  // The arrays whose elements are varied: from [set], else from the scenario file.
  std::optional<toml::table> scenario_table;
  for (const VariedKey& k : def.vary) {
    if (!k.index || def.base_arrays.count(k.path)) continue;
    std::optional<ParameterValue> base;
    const auto it = std::find_if(def.set.begin(), def.set.end(), [&](const Override& o) { return o.first == k.path; });
    if (it != def.set.end()) {
      base = it->second;
    } else {
      if (!scenario_table) {
        try {
          scenario_table = parse_toml_file(def.scenario);
        } catch (const ConfigError& e) {
          throw ConfigError(fmt::format("{}: key 'scenario': {}", path, e.what()));
        }
      }
      if (const toml::node* n = find_dotted(*scenario_table, k.path)) base = from_node(*n);
      if (!base) {
        root.fail(join_key("vary", k.key),
                  fmt::format("{} has no array '{}' to change element {} of; give the whole array in [set]", def.scenario,
                              k.path, *k.index));
      }
    }
    const auto* array = std::get_if<std::vector<double>>(&base->v);
    if (array == nullptr) root.fail(join_key("vary", k.key), fmt::format("'{}' is not an array of numbers", k.path));
    if (static_cast<std::size_t>(*k.index) >= array->size()) {
      root.fail(join_key("vary", k.key), fmt::format("index {} is outside '{}' ({} elements)", *k.index, k.path, array->size()));
    }
    def.base_arrays[k.path] = *array;
  }
  try {
    def.validate();
  } catch (const SettingError& e) {
    throw ConfigError(fmt::format("{}: {}", path, e.what()));
  }
  return def;
}

toml::table override_table(const std::vector<Override>& overrides) {
  toml::table t;
  for (const auto& [written, value] : overrides) {
    const std::string key = trim(written);
    // The node `uuvmpc run --set key=<value.literal()>` parses to (literals read back exactly).
    struct Node {
      toml::table& t;
      const std::string& key;
      void operator()(bool b) const { t.insert_or_assign(key, b); }
      void operator()(long long i) const { t.insert_or_assign(key, static_cast<int64_t>(i)); }
      void operator()(double x) const { t.insert_or_assign(key, x); }
      void operator()(const std::string& s) const { t.insert_or_assign(key, s); }
      void operator()(const std::vector<double>& a) const {
        toml::array arr;
        for (const double x : a) arr.push_back(x);
        t.insert_or_assign(key, std::move(arr));
      }
    };
    if (key.empty()) throw ConfigError(fmt::format("--set '={}': the key is empty", value.literal()));
    std::visit(Node{t, key}, value.v);
  }
  return t;
}

ScenarioFactory campaign_scenario_factory(const CampaignDefinition& def) {
  // The scenario file and the vehicle files it names are read once; each run copies the parsed
  // tree and sets its values on it.
  auto source = std::make_shared<const ScenarioSource>(def.scenario);
  return [source](const std::vector<Override>& overrides) { return source->load(override_table(overrides)); };
}

CampaignTable run_campaign(const CampaignDefinition& def, const CampaignOptions& options) {
  try {
    return uuvmpc::run_campaign(def, campaign_scenario_factory(def), options);
  } catch (const SettingError& e) {
    const std::string k = campaign_key(def, e.key());
    if (k.empty()) throw ConfigError(fmt::format("{}: {}", def.file, e.what()));
    throw ConfigError(def.file, k, e.problem());
  } catch (const ConfigError& e) {
    // The scenario reader's key, as data: the campaign names its own key that set it, if any.
    const std::string k = campaign_key(def, e.key());
    const std::string what = fmt::format("with the values of the first run: {}", e.what());
    if (k.empty()) throw ConfigError(fmt::format("{}: {}", def.file, what));
    throw ConfigError(def.file, k, what);
  }
}

nlohmann::json campaign_json(const CampaignDefinition& def, const ShardSpec& shard) {
  using nlohmann::json;
  json vary = json::array();
  for (const VariedKey& k : def.vary) vary.push_back({{"key", k.key}, {"distribution", k.distribution.text}});
  json set = json::array();
  for (const auto& [key, value] : def.set) set.push_back({{"key", key}, {"value", value.literal()}});
  json arrays = json::object();
  for (const auto& [key, a] : def.base_arrays) arrays[key] = a;
  const auto [first, end] = shard_range(def.total_runs(), shard);
  return {{"campaign", def.file},
          {"scenario", def.scenario},
          {"controllers", def.controllers},
          {"runs", def.runs},
          {"seed", def.seed},
          {"vary", vary},
          {"set", set},
          {"base_arrays", arrays},
          {"grid_size", def.grid_size()},
          {"total_runs", def.total_runs()},
          {"shard", {{"index", shard.index}, {"count", shard.count}, {"first_run", first}, {"end_run", end}}}};
}

CampaignDefinition campaign_from_json(const nlohmann::json& j, const std::string& file) {
  CampaignDefinition def;
  try {
    def.file = j.at("campaign").get<std::string>();
    def.scenario = j.at("scenario").get<std::string>();
    def.controllers = j.at("controllers").get<std::vector<std::string>>();
    def.runs = j.at("runs").get<long long>();
    def.seed = j.at("seed").get<std::uint64_t>();
    for (const auto& v : j.at("vary")) {
      VariedKey k;
      k.key = v.at("key").get<std::string>();
      std::tie(k.path, k.index) = split_index(k.key);
      k.distribution = parse_distribution(v.at("distribution").get<std::string>());
      def.vary.push_back(std::move(k));
    }
    for (const auto& s : j.at("set")) def.set.emplace_back(s.at("key").get<std::string>(), parse_literal(s.at("value").get<std::string>()));
    for (const auto& [key, a] : j.at("base_arrays").items()) def.base_arrays[key] = a.get<std::vector<double>>();
    def.validate();
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(fmt::format("{}: not a campaign.json of uuvmpc: {}", file, e.what()));
  } catch (const SettingError& e) {
    throw ConfigError(fmt::format("{}: {}", file, e.what()));
  }
  return def;
}

std::string campaign_csv(const CampaignTable& table) {
  std::vector<std::string> header = {"run"};
  if (table.has_grid) header.insert(header.end(), {"sample", "grid"});
  header.emplace_back("controller");
  header.insert(header.end(), table.parameter_keys.begin(), table.parameter_keys.end());
  header.insert(header.end(), {"outcome", "reasons"});
  header.insert(header.end(), table.metric_columns.begin(), table.metric_columns.end());
  header.emplace_back("note");
  std::string s;
  for (std::size_t i = 0; i < header.size(); ++i) s += (i ? "," : "") + csv_field(header[i]);
  s += '\n';
  for (const CampaignRow& r : table.rows) {
    s += fmt::format("{}", r.run);
    if (table.has_grid) s += fmt::format(",{},{}", r.sample, r.grid);
    s += ',' + csv_field(r.controller);
    for (const std::string& p : r.parameters) s += ',' + csv_field(p);
    s += r.failed() ? ",failed," : ",ok,";
    s += csv_field(fmt::format("{}", fmt::join(r.reasons, ";")));
    for (const auto& m : r.metrics) s += m ? fmt::format(",{}", *m) : std::string(",");
    s += ',' + csv_field(r.note);
    s += '\n';
  }
  return s;
}

CampaignTable read_campaign_csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  for (CsvRecord& r : parse_csv(read_text_file(path), path)) rows.push_back(std::move(r.fields));
  if (rows.empty()) throw ConfigError(fmt::format("{}: empty file (no header)", path));
  const std::vector<std::string>& h = rows.front();
  auto index_of = [&](const std::string& name) -> std::size_t {
    const auto it = std::find(h.begin(), h.end(), name);
    if (it == h.end()) throw ConfigError(fmt::format("{}: line 1: no column '{}' (not a runs.csv of uuvmpc)", path, name));
    return static_cast<std::size_t>(it - h.begin());
  };
  CampaignTable t;
  const std::size_t controller = index_of("controller"), outcome = index_of("outcome"), reasons = index_of("reasons"),
                    note = index_of("note");
  if (h.front() != "run" || note + 1 != h.size() || !(controller < outcome && outcome + 1 == reasons && reasons < note)) {
    throw ConfigError(fmt::format("{}: line 1: unexpected columns (not a runs.csv of uuvmpc)", path));
  }
  t.has_grid = controller == 3;
  if (t.has_grid && (h[1] != "sample" || h[2] != "grid")) {
    throw ConfigError(fmt::format("{}: line 1: unexpected columns (not a runs.csv of uuvmpc)", path));
  }
  t.parameter_keys.assign(h.begin() + static_cast<long>(controller) + 1, h.begin() + static_cast<long>(outcome));
  t.metric_columns.assign(h.begin() + static_cast<long>(reasons) + 1, h.begin() + static_cast<long>(note));
  for (std::size_t line = 1; line < rows.size(); ++line) {
    const auto& cells = rows[line];
    auto bad = [&](const std::string& what) {
      return ConfigError(fmt::format("{}: line {}: {}", path, line + 1, what));
    };
    if (cells.size() != h.size()) throw bad(fmt::format("{} fields, the header has {}", cells.size(), h.size()));
    CampaignRow r;
    auto integer = [&](std::size_t c) {
      const auto v = to_integer(cells[c]);
      if (!v) throw bad(fmt::format("column '{}': not an integer ('{}')", h[c], cells[c]));
      return *v;
    };
    r.run = integer(0);
    r.sample = t.has_grid ? integer(1) : r.run;
    r.grid = t.has_grid ? integer(2) : 0;
    r.controller = cells[controller];
    r.parameters.assign(cells.begin() + static_cast<long>(controller) + 1, cells.begin() + static_cast<long>(outcome));
    if (!cells[reasons].empty()) {
      std::string rest = cells[reasons];
      for (std::size_t p = 0; p != std::string::npos;) {
        const auto q = rest.find(';', p);
        r.reasons.push_back(rest.substr(p, q == std::string::npos ? q : q - p));
        p = q == std::string::npos ? q : q + 1;
      }
    }
    if ((cells[outcome] == "failed") != r.failed() || (cells[outcome] != "ok" && cells[outcome] != "failed")) {
      throw bad(fmt::format("outcome '{}' does not match the reasons '{}'", cells[outcome], cells[reasons]));
    }
    for (std::size_t c = reasons + 1; c < note; ++c) {
      if (cells[c].empty()) {
        r.metrics.emplace_back(std::nullopt);
        continue;
      }
      const auto x = to_double(cells[c]);
      if (!x) throw bad(fmt::format("column '{}': not a finite number ('{}')", h[c], cells[c]));
      r.metrics.emplace_back(*x);
    }
    r.note = cells[note];
    t.rows.push_back(std::move(r));
  }
  return t;
}

MergedCampaign merge_campaign_dirs(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw ConfigError("campaign merge: no folders given");
  struct Part {
    std::string dir;
    nlohmann::json json;
    ShardSpec shard;
    CampaignTable table;
  };
  std::vector<Part> parts;
  for (const std::string& d : dirs) {
    Part p;
    p.dir = d;
    const std::string jf = (fs::path(d) / "campaign.json").string();
    try {
      p.json = nlohmann::json::parse(read_text_file(jf));
      p.shard.index = p.json.at("shard").at("index").get<long long>();
      p.shard.count = p.json.at("shard").at("count").get<long long>();
    } catch (const nlohmann::json::exception& e) {
      throw ConfigError(fmt::format("{}: not a campaign.json of uuvmpc: {}", jf, e.what()));
    }
    p.table = read_campaign_csv((fs::path(d) / "runs.csv").string());
    parts.push_back(std::move(p));
  }
  auto definition = [](nlohmann::json j) {
    j.erase("shard");
    return j;
  };
  const nlohmann::json common = definition(parts.front().json);
  const long long n = parts.front().shard.count;
  for (const Part& p : parts) {
    if (definition(p.json) != common) {
      throw ConfigError(fmt::format("{}: a shard of another campaign than {} (campaign.json differs)", p.dir, parts.front().dir));
    }
    if (p.shard.count != n) throw ConfigError(fmt::format("{}: shard of {} slices, {} has {}", p.dir, p.shard.count, parts.front().dir, n));
  }
  std::sort(parts.begin(), parts.end(), [](const Part& a, const Part& b) { return a.shard.index < b.shard.index; });
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0 && parts[i].shard.index == parts[i - 1].shard.index) {
      throw ConfigError(fmt::format("{} and {}: both are shard {}/{}", parts[i - 1].dir, parts[i].dir, parts[i].shard.index, n));
    }
  }
  for (long long s = 1; s <= n; ++s) {
    if (std::none_of(parts.begin(), parts.end(), [&](const Part& p) { return p.shard.index == s; })) {
      throw ConfigError(fmt::format("campaign merge: shard {}/{} is missing (given: {})", s, n, fmt::join(dirs, ", ")));
    }
  }
  MergedCampaign m;
  m.def = campaign_from_json(parts.front().json, (fs::path(parts.front().dir) / "campaign.json").string());
  m.table.parameter_keys = parts.front().table.parameter_keys;
  m.table.metric_columns = parts.front().table.metric_columns;
  m.table.has_grid = parts.front().table.has_grid;
  const std::size_t nc = m.def.controllers.size();
  for (Part& p : parts) {
    const std::string csv = (fs::path(p.dir) / "runs.csv").string();
    if (p.table.parameter_keys != m.table.parameter_keys || p.table.metric_columns != m.table.metric_columns ||
        p.table.has_grid != m.table.has_grid) {
      throw ConfigError(fmt::format("{}: other columns than {}", csv, parts.front().dir));
    }
    const auto [first, end] = shard_range(m.def.total_runs(), p.shard);
    if (p.table.rows.size() != static_cast<std::size_t>(end - first) * nc) {
      throw ConfigError(fmt::format("{}: {} rows, shard {}/{} has {} runs x {} controllers", csv, p.table.rows.size(),
                                    p.shard.index, n, end - first, nc));
    }
    for (std::size_t i = 0; i < p.table.rows.size(); ++i) {
      const CampaignRow& r = p.table.rows[i];
      if (r.run != first + static_cast<long long>(i / nc) || r.controller != m.def.controllers[i % nc]) {
        throw ConfigError(fmt::format("{}: line {}: expected run {} with {}", csv, i + 2, first + static_cast<long long>(i / nc),
                                      m.def.controllers[i % nc]));
      }
    }
    m.table.rows.insert(m.table.rows.end(), std::make_move_iterator(p.table.rows.begin()),
                        std::make_move_iterator(p.table.rows.end()));
  }
  return m;
}

}  // namespace uuvmpc::io
