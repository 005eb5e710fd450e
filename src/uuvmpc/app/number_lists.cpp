// The comma-separated number lists of the command line's options (--state, --thrust, --wrench).
#include <cmath>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "uuvmpc/app/commands.hpp"

namespace uuvmpc::app {

std::vector<double> parse_numbers(const std::string& text, std::size_t n, const std::string& what) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string item = text.substr(pos, comma - pos);
    double x = 0.0;
    std::size_t used = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) throw UsageError(fmt::format("{}: '{}' is not a number", what, item));
    if (!std::isfinite(x)) throw UsageError(fmt::format("{}: values must be finite (got '{}')", what, item));
    out.push_back(x);
    pos = comma + 1;
  }
  if (out.size() != n) {
    throw UsageError(fmt::format("{}: expected {} comma-separated numbers, got {}", what, n, out.size()));
  }
  return out;
}

Vec4 parse_vec4(const std::string& text, const std::string& what) {
  const auto v = parse_numbers(text, 4, what);
  return Vec4(v[0], v[1], v[2], v[3]);
}

}  // namespace uuvmpc::app
