#pragma once
// Internal to the analysis layer: argument checks shared by its .cpp files.
#include <cmath>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>

namespace uuvmpc::detail {

[[noreturn]] inline void invalid(const std::string& what) { throw std::invalid_argument(what); }

/// Throws unless every value is finite.
inline void require_finite(std::span<const double> v, const char* name) {
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (!std::isfinite(v[k])) {
      invalid(std::string(name) + "[" + std::to_string(k) + "] is not finite");
    }
  }
}

/// Throws unless t and v have the same length, t is finite and strictly increasing, v is finite.
inline void require_series(std::span<const double> t, std::span<const double> v, const char* t_name,
                           const char* v_name) {
  if (t.size() != v.size()) {
    invalid(std::string(t_name) + " and " + v_name + " differ in length (" + std::to_string(t.size()) +
            " vs " + std::to_string(v.size()) + ")");
  }
  require_finite(t, t_name);
  require_finite(v, v_name);
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (!(t[k] > t[k - 1])) {
      invalid(std::string(t_name) + " is not strictly increasing at index " + std::to_string(k));
    }
  }
}

/// Integral of |v| over t for the piecewise-linear signal through the samples: the trapezoidal
/// rule, with intervals where v changes sign split at the zero crossing.
inline double integral_abs(std::span<const double> t, std::span<const double> v) noexcept {
  double sum = 0.0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    const double h = t[k] - t[k - 1];
    const double a = v[k - 1];
    const double b = v[k];
    if ((a >= 0.0) == (b >= 0.0) || a == 0.0 || b == 0.0) {
      sum += 0.5 * h * std::abs(a + b);
    } else {
      sum += 0.5 * h * (a * a + b * b) / (std::abs(a) + std::abs(b));
    }
  }
  return sum;
}

}  // namespace uuvmpc::detail
