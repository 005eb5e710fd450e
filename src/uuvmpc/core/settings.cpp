#include "uuvmpc/core/settings.hpp"

#include <algorithm>
#include <cctype>

#include <fmt/format.h>

namespace uuvmpc {

bool Range::contains(double x) const noexcept {
  if (std::isnan(x)) return false;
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

std::string Range::as_number() const {
  if (!std::isfinite(lo) && !std::isfinite(hi)) return "a finite number";
  return "a number " + describe();
}

std::string range_problem(Range range, double x) {
  if (!std::isfinite(x)) {
    if (!std::isfinite(range.lo) && !std::isfinite(range.hi)) return fmt::format("must be a finite number (got {})", x);
    return fmt::format("must be a finite number {} (got {})", range.describe(), x);
  }
  if (!range.contains(x)) return fmt::format("must be {} (got {:g})", range.describe(), x);
  return {};
}

std::string integer_problem(long long lo, long long hi, long long x) {
  if (x < lo || x > hi) return fmt::format("must be an integer in [{}, {}] (got {})", lo, hi, x);
  return {};
}

SettingError::SettingError(std::string key, std::string problem)
    : std::invalid_argument(fmt::format("key '{}': {}", key, problem)), key_(std::move(key)),
      problem_(std::move(problem)) {}

SettingError SettingError::prefixed(std::string_view prefix) const { return {join_key(prefix, key_), problem_}; }

std::string join_key(std::string_view prefix, std::string_view key) {
  if (prefix.empty()) return std::string(key);
  if (key.empty()) return std::string(prefix);
  return fmt::format("{}.{}", prefix, key);
}

namespace {
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (same ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}
}  // namespace

std::optional<std::string> nearest_name(std::string_view name, const std::vector<std::string>& allowed) {
  std::optional<std::string> best;
  std::size_t best_d = std::max<std::size_t>(1, name.size() / 3) + 1;
  for (const std::string& a : allowed) {
    const std::size_t d = edit_distance(name, a);
    if (d < best_d) {
      best_d = d;
      best = a;
    }
  }
  return best;
}

}  // namespace uuvmpc
