#include "uuvmpc/io/config_reader.hpp"

#include <cmath>
#include <algorithm>
#include <filesystem>

#include <fmt/format.h>

namespace uuvmpc::io {

bool Range::contains(double x) const {
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  if (hi_open ? !(x < hi) : !(x <= hi)) return false;
  return true;
}

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) return fmt::format("in {}{:g}, {:g}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]");
  if (has_lo) return fmt::format("{} {:g}", lo_open ? ">" : ">=", lo);
  if (has_hi) return fmt::format("{} {:g}", hi_open ? "<" : "<=", hi);
  return "a finite number";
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
  throw ConfigError(fmt::format("{}: key '{}': {}", file_, path(key), what));
}

bool TableReader::has(std::string_view key) const { return table_->contains(key); }

const toml::node* TableReader::get(std::string_view key) {
  const toml::node* n = table_->get(key);
  if (n) read_.emplace(key);
  return n;
}

double TableReader::to_number(const toml::node& n, std::string_view key, Range range) const {
  double x = 0.0;
  if (auto i = n.value_exact<int64_t>()) {
    x = static_cast<double>(*i);
  } else if (auto d = n.value_exact<double>()) {
    x = *d;
  } else {
    fail(key, fmt::format("must be a number {}", range.describe()));
  }
  if (!std::isfinite(x)) fail(key, fmt::format("must be finite (got {}), {}", x, range.describe()));
  if (!range.contains(x)) fail(key, fmt::format("must be {} (got {:g})", range.describe(), x));
  return x;
}

double TableReader::number(std::string_view key, Range range) {
  const toml::node* n = get(key);
  if (!n) fail(key, fmt::format("is required (a number {})", range.describe()));
  return to_number(*n, key, range);
}

double TableReader::number_or(std::string_view key, double fallback, Range range) {
  const toml::node* n = get(key);
  return n ? to_number(*n, key, range) : fallback;
}

int TableReader::integer(std::string_view key, int lo, int hi) {
  const toml::node* n = get(key);
  if (!n) fail(key, fmt::format("is required (an integer in [{}, {}])", lo, hi));
  auto i = n->value_exact<int64_t>();
  if (!i || *i < lo || *i > hi) fail(key, fmt::format("must be an integer in [{}, {}]", lo, hi));
  return static_cast<int>(*i);
}

int TableReader::integer_or(std::string_view key, int fallback, int lo, int hi) {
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
  if (!n) fail(key, "is required (a string)");
  auto s = n->value_exact<std::string>();
  if (!s) fail(key, "must be a string");
  return *s;
}

std::string TableReader::string_or(std::string_view key, std::string fallback) {
  return has(key) ? string(key) : fallback;
}

std::string TableReader::choice_or(std::string_view key, std::string fallback,
                                   const std::vector<std::string>& allowed) {
  std::string s = string_or(key, fallback);
  for (const auto& a : allowed) {
    if (a == s) return s;
  }
  fail(key, fmt::format("must be one of {} (got \"{}\")", fmt::join(allowed, ", "), s));
}

std::vector<double> TableReader::numbers(std::string_view key, Range range, std::size_t min_size) {
  const toml::node* n = get(key);
  if (!n) fail(key, "is required (an array of numbers)");
  const toml::array* arr = n->as_array();
  if (!arr) fail(key, "must be an array of numbers");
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
  const toml::array* arr = n ? n->as_array() : nullptr;
  const std::string what = fmt::format("must be a non-empty array of strings among {}", fmt::join(allowed, ", "));
  if (!arr || arr->empty()) fail(key, what);
  std::vector<std::string> out;
  for (const auto& item : *arr) {
    const auto s = item.value_exact<std::string>();
    if (!s || std::find(allowed.begin(), allowed.end(), *s) == allowed.end()) fail(key, what);
    out.push_back(*s);
  }
  return out;
}

Vec4 TableReader::vec4(std::string_view key, Range range) {
  const toml::node* n = get(key);
  if (!n) fail(key, "is required (an array of 4 numbers)");
  const toml::array* arr = n->as_array();
  if (!arr || arr->size() != 4) fail(key, fmt::format("must be an array of 4 numbers, each {}", range.describe()));
  Vec4 v;
  for (int i = 0; i < 4; ++i) v[i] = to_number((*arr)[static_cast<std::size_t>(i)], fmt::format("{}[{}]", key, i), range);
  return v;
}

Vec4 TableReader::vec4_or(std::string_view key, const Vec4& fallback, Range range) {
  return has(key) ? vec4(key, range) : fallback;
}

TableReader TableReader::table(std::string_view key) {
  auto t = table_if(key);
  if (!t) fail(key, "is required (a table)");
  return std::move(*t);
}

std::optional<TableReader> TableReader::table_if(std::string_view key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::table* t = n->as_table();
  if (!t) fail(key, "must be a table");
  return TableReader(*t, file_, path(key));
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
  for (const auto& [k, v] : *table_) {
    if (!read_.contains(k.str())) {
      throw ConfigError(fmt::format("{}: unknown key '{}'", file_, path(k.str())));
    }
  }
}

}  // namespace uuvmpc::io
