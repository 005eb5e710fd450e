#include "uuvmpc/control/thruster_mpc.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/QR>
#include <fmt/format.h>

namespace uuvmpc {

void ThrusterMpcSettings::validate() const {
  MpcSettings::validate();
  validate_fields(*this);
}

ThrusterSet ThrusterSet::from_layout(const ThrusterLayout& layout) {
  layout.validate();
  const Eigen::Index n = layout.size();
  const Eigen::MatrixXd B6 = layout.matrix();
  ThrusterSet set;
  set.B.resize(4, n);
  for (int r = 0; r < 4; ++r) set.B.row(r) = B6.row(kAllocationRows4Dof[static_cast<std::size_t>(r)]);
  set.lower = layout.lower_limits();
  set.upper = layout.upper_limits();
  set.rate.resize(n);
  set.time_constant.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Thruster& t = layout.thrusters[static_cast<std::size_t>(i)];
    set.rate[i] = t.rate();
    set.time_constant[i] = t.time_constant;
  }
  set.names = layout.names();
  return set;
}

void ThrusterSet::validate() const {
  const SettingsValidator v;
  const Eigen::Index n = B.cols();
  if (n < 1) v.fail("thruster", "the thruster-level MPC needs at least one thruster ([[thruster]] entries)");
  if (lower.size() != n || upper.size() != n || rate.size() != n || time_constant.size() != n ||
      (!names.empty() && static_cast<Eigen::Index>(names.size()) != n)) {
    v.fail("thruster", "allocation matrix, limits, rates and time constants must have one entry per thruster");
  }
  if (!B.allFinite()) v.fail("thruster", "the allocation matrix must be finite");
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string key = fmt::format("thruster[{}]", i);
    if (!(lower[i] <= 0.0) || !std::isfinite(lower[i])) v.fail((key + ".max_reverse").c_str(), "must be finite and >= 0");
    if (!(upper[i] > 0.0) || !std::isfinite(upper[i])) v.fail((key + ".max_forward").c_str(), "must be finite and > 0");
    if (!(rate[i] >= 0.0) || !std::isfinite(rate[i])) v.fail((key + ".rate_limit").c_str(), "must be finite and >= 0");
    if (!(time_constant[i] >= 0.0) || !std::isfinite(time_constant[i])) {
      v.fail((key + ".time_constant").c_str(), "must be finite and >= 0");
    }
  }
}

bool ThrusterSet::equal_time_constants() const noexcept {
  return time_constant.size() == 0 || time_constant.maxCoeff() == time_constant.minCoeff();
}

double ThrusterSet::model_time_constant() const noexcept {
  if (time_constant.size() == 0) return 0.0;
  return equal_time_constants() ? time_constant[0] : time_constant.mean();
}

namespace {

const ThrusterLayout& layout_of(const std::shared_ptr<const VehicleModel>& model) {
  if (!model) throw std::invalid_argument("controller: no vehicle model");
  if (model->vehicle().thruster_layout.empty()) {
    SettingsValidator().fail("thruster", "the vehicle has no [[thruster]] layout: the thruster-level MPC needs one");
  }
  return model->vehicle().thruster_layout;
}

/// The vehicle model with the thrusters' wrench lag (ThrusterSet::model_time_constant) in place
/// of the per-DOF box's time constant, when they differ; else the model itself.
std::shared_ptr<const VehicleModel> with_thruster_lag(std::shared_ptr<const VehicleModel> model,
                                                      const ThrusterSet& thrusters) {
  if (!model) throw std::invalid_argument("controller: no vehicle model");
  thrusters.validate();
  const double T = thrusters.model_time_constant();
  if (model->vehicle().thrusters.time_constant == T) return model;
  Vehicle v = model->vehicle();
  v.thrusters.time_constant = T;
  return std::make_shared<const VehicleModel>(std::move(v));
}

/// The settings with Np, Q and R resolved from the vehicle (MpcSettings::resolved).
ThrusterMpcSettings resolved_settings(const ThrusterMpcSettings& settings, const VehicleModel& model, double Ts) {
  settings.validate();
  ThrusterMpcSettings s = settings;
  static_cast<MpcSettings&>(s) = settings.MpcSettings::resolved(model, Ts);
  return s;
}

}  // namespace

ThrusterMpcController::ThrusterMpcController(std::shared_ptr<const VehicleModel> model, double Ts,
                                             const ThrusterMpcSettings& settings)
    : ThrusterMpcController(model, Ts, ThrusterSet::from_layout(layout_of(model)), settings) {}

ThrusterMpcController::ThrusterMpcController(std::shared_ptr<const VehicleModel> model, double Ts,
                                             ThrusterSet thrusters, const ThrusterMpcSettings& settings)
    : Controller(with_thruster_lag(std::move(model), thrusters), Ts),
      s_(resolved_settings(settings, this->model(), Ts)),
      thr_(std::move(thrusters)),
      core_(this->model(), Ts, s_, static_cast<int>(thr_.size())) {
  const Eigen::Index n = thr_.size();
  if (s_.thruster_weight == 0.0) {
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Eigen::MatrixXd(thr_.B));
    if (cod.rank() < n) {
      SettingsValidator().fail("thruster_weight",
                               fmt::format("must be > 0: {} thrusters act in {} independent directions (redundant)", n,
                                           cod.rank()));
    }
  }
  health_ = Eigen::VectorXd::Ones(n);
  f_lo_ = s_.thrust_margin * thr_.lower;
  f_hi_ = s_.thrust_margin * thr_.upper;
  df_.resize(n);
  reg_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    // Thruster::rate(), or (no rate, no lag) the full range in rate_full_range_s as the wrench MPC.
    const double rate = thr_.rate[i] > 0.0 ? thr_.rate[i] : (thr_.upper[i] - thr_.lower[i]) / s_.rate_full_range_s;
    df_[i] = rate * sample_time();
    const double capacity = std::max(thr_.upper[i], -thr_.lower[i]);
    reg_[i] = s_.thruster_weight / (capacity * capacity);
  }
  lo_ = f_lo_;
  hi_ = f_hi_;
  B_eff_ = thr_.B;
  RB_ = thr_.B;
  Rv_ = Eigen::MatrixXd::Zero(n, n);
  apply_health();
  reset(Vec8::Zero(), Vec4::Zero());
  if (!settings.Q && s_.noise_budget > 0.0) {
    const ThrusterLimits& lim = this->model().vehicle().thrusters;
    (void)core_.fit_output_weight_to_noise(this->model(), Vec8::Zero(), s_.noise_budget, lim.smaller());
    s_.Q = *core_.settings().Q;
    reset(Vec8::Zero(), Vec4::Zero());
  }
  if (!settings.preview_time && s_.preview) {
    s_.preview_time = core_.fit_preview_time(this->model(), Vec8::Zero());
    reset(Vec8::Zero(), Vec4::Zero());
  }
}

void ThrusterMpcController::apply_health() noexcept {
  for (Eigen::Index i = 0; i < thr_.size(); ++i) {
    B_eff_.col(i) = health_[i] * thr_.B.col(i);
    const bool lost = health_[i] == 0.0;
    lo_[i] = lost ? 0.0 : f_lo_[i];
    hi_[i] = lost ? 0.0 : f_hi_[i];
    if (lost) core_.set_previous_input(i, 0.0);
  }
  // Rv = B^T diag(R) B + diag(thruster_weight / c^2) (coefficient-wise products: no work buffers).
  RB_ = s_.R->asDiagonal() * B_eff_;
  Rv_.noalias() = B_eff_.transpose().lazyProduct(RB_);
  Rv_.diagonal() += reg_;
  core_.set_input_matrix(B_eff_);
  core_.set_limits(lo_, hi_, df_);
  core_.set_input_weight(Rv_);
}

void ThrusterMpcController::set_thruster_health(std::span<const double> efficiency) noexcept {
  if (static_cast<Eigen::Index>(efficiency.size()) != thr_.size()) return;
  for (double e : efficiency) {
    if (!std::isfinite(e)) return;
  }
  for (Eigen::Index i = 0; i < thr_.size(); ++i) health_[i] = std::clamp(efficiency[static_cast<std::size_t>(i)], 0.0, 1.0);
  apply_health();
}

Vec4 ThrusterMpcController::on_reset(const Vec8& x0, const Vec4& u0) {
  // The wrench u0 as thruster forces: the least-squares smallest f (pseudo-inverse of B diag(health)),
  // clipped into the bounds by the core.
  const Eigen::VectorXd f0 =
      Eigen::MatrixXd(B_eff_).completeOrthogonalDecomposition().pseudoInverse() * Eigen::VectorXd(u0);
  return core_.reset(model(), x0, f0);
}

bool ThrusterMpcController::restore(const State& s) noexcept {
  if (!core_.restore(s)) return false;
  set_last_command(core_.command());
  return true;
}

}  // namespace uuvmpc
