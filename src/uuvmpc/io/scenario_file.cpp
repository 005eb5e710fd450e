#include "uuvmpc/io/scenario_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <numbers>

#include <fmt/format.h>

#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/csv.hpp"
#include "uuvmpc/io/vehicle_file.hpp"

namespace uuvmpc::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// [xi eta zeta psi_deg] -> SI with radians.
Vec4 pose_from_file(Vec4 v) {
  v[3] *= kDeg;
  return v;
}

/// The `trajectory = "file.csv"` of [reference]: columns t,xi,eta,zeta,psi_deg (a header line
/// naming them is optional; blank lines and '#' comments are skipped), times increasing; errors
/// name the file, line and column.
std::vector<ReferenceSchedule::Point> read_trajectory_csv(const std::string& file, Interpolation interpolation) {
  static const char* names[5] = {"t", "xi", "eta", "zeta", "psi_deg"};
  std::vector<ReferenceSchedule::Point> out;
  for (const CsvRecord& record : parse_csv(read_text_file(file), file, {.comments = true, .trim_fields = true})) {
    const std::vector<std::string>& cells = record.fields;
    const std::size_t line_no = record.line;
    if (out.empty() && !cells[0].empty() && std::isalpha(static_cast<unsigned char>(cells[0][0])) != 0) {  // the header
      for (std::size_t i = 0; i < 5; ++i) {
        if (i >= cells.size() || cells[i] != names[i]) {
          throw ConfigError(fmt::format("{}:{}:{}: the header must be t,xi,eta,zeta,psi_deg", file, line_no, i + 1));
        }
      }
      if (cells.size() != 5) throw ConfigError(fmt::format("{}:{}:6: the header must be t,xi,eta,zeta,psi_deg", file, line_no));
      continue;
    }
    if (cells.size() != 5) {
      throw ConfigError(fmt::format("{}:{}: expected 5 columns t,xi,eta,zeta,psi_deg (got {})", file, line_no, cells.size()));
    }
    double v[5];
    for (int i = 0; i < 5; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(cells[i].c_str(), &end);
      if (cells[i].empty() || end == nullptr || *end != '\0' || !std::isfinite(v[i])) {
        throw ConfigError(fmt::format("{}:{}:{}: column '{}': '{}' is not a finite number", file, line_no, i + 1, names[i],
                                      cells[i]));
      }
    }
    if (v[0] < 0.0 || (!out.empty() && !(v[0] > out.back().time))) {
      throw ConfigError(fmt::format("{}:{}:1: column 't': times must be >= 0 and increase (got {:g})", file, line_no, v[0]));
    }
    ReferenceSchedule::Point p;
    p.time = v[0];
    p.value = pose_from_file(Vec4(v[1], v[2], v[3], v[4]));
    p.interpolation = interpolation;
    out.push_back(p);
  }
  if (out.empty()) throw ConfigError(fmt::format("{}: no rows (columns t,xi,eta,zeta,psi_deg)", file));
  return out;
}

/// The parts of a dotted override key ("mpc.Np" -> mpc, Np); throws for an empty part.
std::vector<std::string> key_parts(const std::string& key, const std::string& path) {
  std::vector<std::string> parts;
  for (std::size_t start = 0;;) {
    const std::size_t dot = key.find('.', start);
    parts.push_back(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (parts.back().empty()) {
      throw ConfigError::about(fmt::format("{}: override '{}': empty key part", path, key), path, key);
    }
    if (dot == std::string::npos) return parts;
    start = dot + 1;
  }
}

/// The overrides as one nested table (a patch: "mpc.Np" = 60 -> [mpc] Np = 60). A key whose
/// table part is a value in the file (or in the patch) is refused, as if the file were edited:
/// "override 'duration.x': 'duration' is not a table".
toml::table override_patch(const toml::table& file, const toml::table& overrides, const std::string& path) {
  toml::table patch;
  for (auto&& [k, value] : overrides) {
    const std::string key(k.str());
    const std::vector<std::string> parts = key_parts(key, path);
    toml::table* t = &patch;
    const toml::table* in_file = &file;
    std::string done;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      done = join_key(done, parts[i]);
      const toml::node* f = in_file ? in_file->get(parts[i]) : nullptr;
      toml::node* n = t->get(parts[i]);
      if ((n != nullptr && !n->is_table()) || (n == nullptr && f != nullptr && !f->is_table())) {
        throw ConfigError::about(fmt::format("{}: override '{}': '{}' is not a table", path, key, done), path, key);
      }
      if (n == nullptr) {
        t->insert(parts[i], toml::table{});
        n = t->get(parts[i]);
      }
      t = n->as_table();
      in_file = f ? f->as_table() : nullptr;
    }
    value.visit([&](const auto& v) { t->insert_or_assign(parts.back(), v); });
  }
  return patch;
}

/// The overrides written into the file's table, each value replacing its key (a table given as
/// a value replaces the file's table): for a file that is no scenario without them.
void merge_overrides(toml::table& file, const toml::table& overrides, const std::string& path) {
  for (auto&& [k, value] : overrides) {
    const std::vector<std::string> parts = key_parts(std::string(k.str()), path);
    toml::table* t = &file;
    std::string done;
    for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
      done = join_key(done, parts[i]);
      toml::node* n = t->get(parts[i]);
      if (n == nullptr) {
        t->insert(parts[i], toml::table{});
        n = t->get(parts[i]);
      }
      if (!n->is_table()) {
        throw ConfigError::about(fmt::format("{}: override '{}': '{}' is not a table", path, k.str(), done), path,
                                 std::string(k.str()));
      }
      t = n->as_table();
    }
    value.visit([&](const auto& v) { t->insert_or_assign(parts.back(), v); });
  }
}

/// A word that is no TOML value but is meant as a string (a choice such as `active-set`).
bool bare_word(const std::string& v) {
  if (v.empty() || !std::isalpha(static_cast<unsigned char>(v[0]))) return false;
  if (v == "true" || v == "false" || v == "inf" || v == "nan") return false;
  return std::all_of(v.begin(), v.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' || c == '/';
  });
}

}  // namespace

void add_override(toml::table& overrides, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos) {
    throw ConfigError(fmt::format("--set '{}': expected key=value (e.g. mpc.Np=60)", assignment));
  }
  const std::string key = trim(assignment.substr(0, eq)), value = trim(assignment.substr(eq + 1));
  if (key.empty()) throw ConfigError(fmt::format("--set '{}': the key is empty", assignment));
  if (value.empty()) throw ConfigError(fmt::format("--set '{}': the value is empty", key));
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error& e) {
    if (!bare_word(value)) {
      throw ConfigError(fmt::format("--set '{}': '{}' is not a TOML value ({})", key, value, e.description()));
    }
    parsed.insert("v", value);
  }
  const toml::node* v = parsed.get("v");
  if (v == nullptr || parsed.size() != 1) {
    throw ConfigError(fmt::format("--set '{}': '{}' is not one TOML value", key, value));
  }
  v->visit([&](const auto& x) { overrides.insert_or_assign(key, x); });
}

toml::table parse_overrides(const std::vector<std::string>& assignments) {
  toml::table t;
  for (const std::string& a : assignments) add_override(t, a);
  return t;
}

class ScenarioSource::Files {
 public:
  /// The vehicle of a file, read on the first call.
  Vehicle vehicle(const std::string& file) {
    {
      std::lock_guard lock(mutex_);
      if (const auto it = vehicles_.find(file); it != vehicles_.end()) return it->second;
    }
    Vehicle v = load_vehicle(file);  // outside the lock: a slow or bad file holds up no other run
    std::lock_guard lock(mutex_);
    vehicles_.emplace(file, v);
    return v;
  }

  /// The rows of a trajectory file, read on the first call, with `interpolation`.
  std::vector<ReferenceSchedule::Point> trajectory(const std::string& file, Interpolation interpolation) {
    std::vector<ReferenceSchedule::Point> points;
    bool found = false;
    {
      std::lock_guard lock(mutex_);
      if (const auto it = trajectories_.find(file); it != trajectories_.end()) {
        points = it->second;
        found = true;
      }
    }
    if (!found) {
      points = read_trajectory_csv(file, Interpolation::kLinear);
      std::lock_guard lock(mutex_);
      trajectories_.emplace(file, points);
    }
    for (ReferenceSchedule::Point& p : points) p.interpolation = interpolation;
    return points;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, Vehicle, std::less<>> vehicles_;
  std::map<std::string, std::vector<ReferenceSchedule::Point>, std::less<>> trajectories_;
};

namespace {

std::string folder_of(const std::string& path) { return std::filesystem::path(path).parent_path().string(); }

/// Sets the keys of `table` on `sc` (Scenario::fields from the root; `patch`: only the keys
/// given, onto a scenario read before), recording them in sc.given.
void walk_scenario(const toml::table& table, const std::string& path, Scenario& sc, bool patch) {
  TableReader root(table, path, "");
  const ReadContext context{folder_of(path), &sc.given, patch};
  walk_settings(root, sc, context);
}

/// Reads the files the tree names (vehicles, a trajectory), those that `before` held already
/// excepted; errors name the key of the file.
void load_files(Scenario& sc, const Scenario* before, ScenarioSource::Files& files) {
  auto vehicle_at = [&](const std::string& file, const char* key) {
    try {
      return files.vehicle(file);
    } catch (const ConfigError& e) {
      throw ConfigError(sc.file, key, e.what());
    }
  };
  if (before == nullptr || before->vehicle_file != sc.vehicle_file) sc.vehicle = vehicle_at(sc.vehicle_file, "vehicle");
  if (sc.plant_vehicle_file.empty()) {
    sc.plant_vehicle.reset();
  } else if (before == nullptr || before->plant_vehicle_file != sc.plant_vehicle_file || !sc.plant_vehicle) {
    sc.plant_vehicle = vehicle_at(sc.plant_vehicle_file, "plant.vehicle");
  }
  const bool same_trajectory = before != nullptr && before->trajectory_file == sc.trajectory_file &&
                               before->reference.interpolation == sc.reference.interpolation;
  if (!sc.trajectory_file.empty() && !same_trajectory) {
    try {
      sc.reference.points = files.trajectory(sc.trajectory_file, sc.reference.interpolation);
    } catch (const ConfigError& e) {
      throw ConfigError(sc.file, "reference.trajectory", e.what());
    }
  }
}

/// The defaults that follow other keys, then the rules between keys; errors name the file.
void derive_and_validate(Scenario& sc) {
  try {
    sc.derive_defaults();
    sc.validate();
  } catch (const SettingError& e) {
    throw ConfigError(sc.file, e.key(), e.problem());
  }
}

/// The tree of a whole table with the files it names, before its derived defaults.
Scenario walk_with_files(const toml::table& table, const std::string& path, ScenarioSource::Files& files) {
  Scenario sc;
  sc.file = path;
  walk_scenario(table, path, sc, false);
  load_files(sc, nullptr, files);
  return sc;
}

/// A scenario from a whole table (the file's, or the file's with overrides merged).
Scenario read_scenario(const toml::table& table, const std::string& path, ScenarioSource::Files& files) {
  Scenario sc = walk_with_files(table, path, files);
  derive_and_validate(sc);
  return sc;
}

}  // namespace

Scenario load_scenario(const std::string& path) { return load_scenario(path, toml::table{}); }

Scenario load_scenario(const std::string& path, const toml::table& overrides) {
  return ScenarioSource(path).load(overrides);
}

ScenarioSource::ScenarioSource(std::string path)
    : path_(std::move(path)), table_(parse_toml_file(path_)), files_(std::make_shared<Files>()) {
  // The file's tree once, with its files; a file that is no scenario without its overrides is
  // read with them at each load instead.
  try {
    base_ = std::make_shared<const Scenario>(walk_with_files(table_, path_, *files_));
  } catch (const ConfigError&) {
    base_.reset();
  }
}

Scenario ScenarioSource::load(const toml::table& overrides) const {
  // A table given as a value (`--set 'plant={dt = 0.05}'`) replaces the file's table as a whole,
  // as written in the file.
  const bool replaces_table =
      std::any_of(overrides.begin(), overrides.end(), [](const auto& kv) { return kv.second.is_table(); });
  if (!base_ || replaces_table) {
    toml::table merged = table_;
    merge_overrides(merged, overrides, path_);
    return read_scenario(merged, path_, *files_);
  }
  const toml::table patch = override_patch(table_, overrides, path_);
  Scenario sc = *base_;
  walk_scenario(patch, path_, sc, true);
  load_files(sc, base_.get(), *files_);
  derive_and_validate(sc);
  return sc;
}

}  // namespace uuvmpc::io
