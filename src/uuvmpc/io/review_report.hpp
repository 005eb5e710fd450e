#pragma once
// What `uuvmpc review` prints: the linear loop's poles, margins and noise, as JSON or text.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "uuvmpc/study/review.hpp"

namespace uuvmpc::io {

/// `uuvmpc review --json`: closed_loop {max_pole_magnitude, stable, poles [[re, im], ...]},
/// thrust_noise_std {Tx Ty Tz Mz} (N, N m), thrust_noise_fraction_of_range, output_noise_std,
/// margins per DOF, the MPC's QP and horizon figures, warnings.
nlohmann::json review_to_json(const ReviewResult& r);
/// The same as text for the terminal.
std::string format_review(const ReviewResult& r);

}  // namespace uuvmpc::io
