#include "uuvmpc/io/config_reader.hpp"

#include <cmath>
#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

namespace uuvmpc::io {

std::string one_line(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  return out;
}

ConfigError::ConfigError(std::string file, std::string key, std::string problem)
    : std::runtime_error(one_line(fmt::format("{}: key '{}': {}", file, key, problem))),
      file_(std::move(file)),
      key_(std::move(key)),
      problem_(std::move(problem)) {}

ConfigError ConfigError::about(const std::string& what, std::string file, std::string key) {
  ConfigError e(what);
  e.file_ = std::move(file);
  e.key_ = std::move(key);
  return e;
}

std::string resolve_file(const ReadContext* context, const std::string& file) {
  if (context == nullptr) return file;
  const std::filesystem::path p(file);
  return (p.is_absolute() ? p : std::filesystem::path(context->folder) / p).lexically_normal().string();
}

toml::table parse_toml_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw ConfigError(fmt::format("{}: no such file", path));
  }
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw ConfigError(fmt::format("{}:{}:{}: TOML syntax error: {}", path, src.begin.line, src.begin.column,
                                  e.description()));
  }
}

TableReader::TableReader(const toml::table& table, std::string file, std::string where)
    : table_(&table), file_(std::move(file)), where_(std::move(where)) {}

std::string TableReader::path(std::string_view key) const {
  return where_.empty() ? std::string(key) : fmt::format("{}.{}", where_, key);
}

void TableReader::fail(std::string_view key, std::string_view what) const {
  throw ConfigError(file_, path(key), std::string(what));
}

bool TableReader::has(std::string_view key) const { return table_->contains(key); }

void TableReader::declare(std::initializer_list<std::string_view> keys) {
  for (const std::string_view k : keys) known_.emplace(k);
}

bool TableReader::has_declared(std::string_view key) {
  known_.emplace(key);
  return has(key);
}

void TableReader::throw_setting_error(const SettingError& e) const {
  throw ConfigError(file_, path(e.key()), e.problem());
}

const toml::node* TableReader::get(std::string_view key) {
  known_.emplace(key);
  const toml::node* n = table_->get(key);
  if (n) read_.emplace(key);
  return n;
}

void TableReader::missing(std::string_view key, std::string_view what) const {
  // A misspelt key leaves the right one missing: name the typo, not only the missing key.
  for (const auto& [k, v] : *table_) {
    if (read_.contains(k.str()) || known_.contains(k.str())) continue;
    if (nearest_name(k.str(), {std::string(key)})) {
      throw ConfigError::about(fmt::format("{}: unknown key '{}' (did you mean '{}'?)", file_, path(k.str()), key), file_,
                               path(k.str()));
    }
  }
  fail(key, what);
}

double TableReader::to_number(const toml::node& n, std::string_view key, Range range) const {
  double x = 0.0;
  if (auto i = n.value_exact<int64_t>()) {
    x = static_cast<double>(*i);
  } else if (auto d = n.value_exact<double>()) {
    x = *d;
  } else {
    fail(key, fmt::format("must be {}", range.as_number()));
  }
  if (const std::string p = range_problem(range, x); !p.empty()) fail(key, p);
  return x;
}

double TableReader::number(std::string_view key, Range range) {
  const toml::node* n = get(key);
  if (!n) missing(key, fmt::format("is required ({})", range.as_number()));
  return to_number(*n, key, range);
}

double TableReader::number_or(std::string_view key, double fallback, Range range) {
  const toml::node* n = get(key);
  return n ? to_number(*n, key, range) : fallback;
}

long long TableReader::integer(std::string_view key, long long lo, long long hi) {
  const toml::node* n = get(key);
  if (!n) missing(key, fmt::format("is required (an integer in [{}, {}])", lo, hi));
  auto i = n->value_exact<int64_t>();
  if (!i) fail(key, fmt::format("must be an integer in [{}, {}]", lo, hi));
  if (const std::string p = integer_problem(lo, hi, *i); !p.empty()) fail(key, p);
  return *i;
}

long long TableReader::integer_or(std::string_view key, long long fallback, long long lo, long long hi) {
  known_.emplace(key);
  return has(key) ? integer(key, lo, hi) : fallback;
}

bool TableReader::boolean_or(std::string_view key, bool fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  auto b = n->value_exact<bool>();
  if (!b) fail(key, "must be true or false");
  return *b;
}

std::string TableReader::string(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) missing(key, "is required (a string)");
  auto s = n->value_exact<std::string>();
  if (!s) fail(key, "must be a string");
  return *s;
}

std::string TableReader::string_or(std::string_view key, std::string fallback) {
  known_.emplace(key);
  return has(key) ? string(key) : fallback;
}

std::string TableReader::choice_or(std::string_view key, std::string fallback,
                                   const std::vector<std::string>& allowed) {
  known_.emplace(key);
  if (has(key) && !get(key)->is_string()) {
    // Not a string at all: say what is allowed, not only the type.
    fail(key, fmt::format("must be one of {} (a quoted string)", fmt::join(allowed, ", ")));
  }
  std::string s = string_or(key, fallback);
  for (const auto& a : allowed) {
    if (a == s) return s;
  }
  fail(key, fmt::format("must be one of {} (got \"{}\")", fmt::join(allowed, ", "), s));
}

std::vector<double> TableReader::numbers(std::string_view key, Range range, std::size_t min_size,
                                         std::size_t exact) {
  const toml::node* n = get(key);
  const std::string what = exact > 0 ? fmt::format("an array of {} numbers, each {}", exact, range.describe())
                                     : fmt::format("an array of numbers, each {}", range.describe());
  if (!n) missing(key, "is required (" + what + ")");
  const toml::array* arr = n->as_array();
  if (!arr) fail(key, "must be " + what);
  if (exact > 0 && arr->size() != exact) fail(key, fmt::format("must be {} (got {} element{})", what, arr->size(), arr->size() == 1 ? "" : "s"));
  if (arr->size() < min_size) fail(key, fmt::format("must have at least {} elements", min_size));
  std::vector<double> out;
  out.reserve(arr->size());
  for (std::size_t i = 0; i < arr->size(); ++i) {
    out.push_back(to_number((*arr)[i], fmt::format("{}[{}]", key, i), range));
  }
  return out;
}

std::vector<std::string> TableReader::strings(std::string_view key, const std::vector<std::string>& allowed) {
  const toml::node* n = get(key);
  const std::string list = fmt::format("a non-empty array of strings among {}", fmt::join(allowed, ", "));
  if (!n) missing(key, "is required (" + list + ")");
  const toml::array* arr = n->as_array();
  const std::string what = "must be " + list;
  if (!arr || arr->empty()) fail(key, what);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    // A bad element is named with what it held.
    const auto s = (*arr)[i].value_exact<std::string>();
    const std::string element = fmt::format("{}[{}]", key, i);
    if (!s) fail(element, fmt::format("must be one of {} (a quoted string)", fmt::join(allowed, ", ")));
    if (std::find(allowed.begin(), allowed.end(), *s) == allowed.end()) {
      fail(element, fmt::format("must be one of {} (got \"{}\")", fmt::join(allowed, ", "), *s));
    }
    out.push_back(*s);
  }
  return out;
}

Vec4 TableReader::vec4(std::string_view key, Range range) { return vector<4>(key, range); }

Vec4 TableReader::vec4_or(std::string_view key, const Vec4& fallback, Range range) {
  known_.emplace(key);
  return has(key) ? vec4(key, range) : fallback;
}

TableReader TableReader::table(std::string_view key) {
  auto t = table_if(key);
  if (!t) missing(key, "is required (a table)");
  return std::move(*t);
}

std::optional<TableReader> TableReader::table_if(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::table* t = n->as_table();
  if (!t) fail(key, "must be a table");
  return TableReader(*t, file_, path(key));
}

bool TableReader::has_tables(std::string_view key) const {
  const toml::node* n = table_->get(key);
  const toml::array* arr = n ? n->as_array() : nullptr;
  return arr && !arr->empty() && arr->is_array_of_tables();
}

std::vector<TableReader> TableReader::tables(std::string_view key) {
  std::vector<TableReader> out;
  const toml::node* n = get(key);
  if (!n) return out;
  const toml::array* arr = n->as_array();
  if (!arr) fail(key, "must be an array of tables");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::table* t = (*arr)[i].as_table();
    if (!t) fail(key, "must be an array of tables");
    out.emplace_back(*t, file_, fmt::format("{}[{}]", path(key), i));
  }
  return out;
}

void TableReader::finish() const {
  const std::vector<std::string> allowed(known_.begin(), known_.end());
  for (const auto& [k, v] : *table_) {
    if (read_.contains(k.str())) continue;
    if (const auto near = nearest_name(k.str(), allowed)) {
      throw ConfigError::about(fmt::format("{}: unknown key '{}' (did you mean '{}'?)", file_, path(k.str()), *near),
                               file_, path(k.str()));
    }
    throw ConfigError::about(fmt::format("{}: unknown key '{}' (allowed here: {})", file_, path(k.str()),
                                         allowed.empty() ? std::string("none") : fmt::format("{}", fmt::join(allowed, ", "))),
                             file_, path(k.str()));
  }
}

}  // namespace uuvmpc::io
