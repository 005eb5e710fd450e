#pragma once
// What `uuvmpc qp-study` writes: qp-study.json and its text table.
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "uuvmpc/study/qp_study.hpp"

namespace uuvmpc::io {

/// qp-study.json: settings, manoeuvres, the exact reference's quality and one entry per
/// configuration (with its figures on the QPs with an active constraint).
nlohmann::json qp_study_to_json(const QpStudyResult& r);
/// The text report of the QP study (what `uuvmpc qp-study` prints).
std::string format_qp_study(const QpStudyResult& r, const nlohmann::json& j);

}  // namespace uuvmpc::io
