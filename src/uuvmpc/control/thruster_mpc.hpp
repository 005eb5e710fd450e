#pragma once
// Thruster-level MPC: the MPC of control/mpc.hpp whose decision variables are the thruster forces
// f (one per thruster of the vehicle's [[thruster]] layout, model/thrusters.hpp) instead of the
// wrench, so that the thrusters' own limits and rate limits are QP constraints and the controller
// never asks for a wrench that no thruster setting delivers (docs/mpc.md, "Thruster-level MPC").
//
// Same augmented incremental formulation, estimator and tuning as the wrench MPC (IncrementalMpc,
// with input matrix G = B_alloc): the model's thrust input is the wrench u = B f, B the rows
// X Y Z N of the layout's allocation matrix (Fossen 2011, eq. 11.2), so
//     Phi(i, j) = Ca Aa^(i-j) Ba B,   i.e. the wrench MPC's Phi times I_Nc (x) B.
// Cost: the wrench MPC's  Y tracking + dU^T Rbar dU  with dU = (I (x) B) dF, plus a small weight
// on each thruster's own increments so that the redundant directions (the null space of B: 3 of
// them for Jiao-long's 7 thrusters) are determined (the QP's Hessian is positive definite):
//     Rv = B^T diag(R) B + thruster_weight diag(1 / c_i^2),   c_i = max(max_forward_i, max_reverse_i),
// i.e. moving one thruster by its full capacity costs thruster_weight (default 0.005; a full move
// of a wrench component, u_max_j, costs R_j u_max_j^2 = 0.3 to 2.4 with the vehicle's default R,
// control/default_tuning.hpp: the thrusters' own weight is about 1/60 of the slowest DOF's).
// Constraints per thruster and sample of the control horizon (eq. 15 on f):
//     -max_reverse_i <= f_i <= max_forward_i  (times thrust_margin),
//     |df_i| <= rate_i Ts,  rate_i = Thruster::rate() (rate_limit, else (max_forward + max_reverse)
//     / time_constant, as the allocator and the thruster plant define it); without either, the
//     full range in rate_full_range_s (as the wrench MPC).
// Lag (actuator_model = "lag"): the thrusters' first-order lags f_d' = (f - f_d) / T_i sum to the
// wrench lag tau' = (B f - tau) / T exactly when every T_i = T; the model (and its estimator) use
// that T. With unequal time constants there is no exact wrench lag: the model uses one lag with
// the mean of the T_i (an approximation; the estimator's thrust process noise absorbs the
// mismatch, as it does for a plant whose lag differs from the model's).
// Health (set_thruster_health, the contract of controller.hpp): efficiency e_i scales column i of
// B (the model, the cost and the wrench reported), a lost thruster (e_i = 0) gets the bounds
// [0, 0] and its previous force is taken as 0; effective from the next step, no allocation.
//
// StepResult::command is the wrench B f the controller expects to deliver ([Tx Ty Tz Mz]);
// thruster_command() is f.
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/model/thrusters.hpp"

namespace uuvmpc {

/// The wrench MPC's settings (MpcSettings: horizons, Q, R, solver, estimator, ...) plus what is
/// specific to the thruster-level MPC. rate_limit (per DOF) does not apply: each thruster has its
/// own rate (rate_full_range_s applies to thrusters without one).
/// The thruster MPC's own defaults (ThrusterMpcSettings; a scenario's [actuation] takes them).
inline constexpr int kThrusterMpcNc = 3;
inline constexpr double kThrusterMpcWeight = 0.005;

struct ThrusterMpcSettings : MpcSettings {
  /// Every default is the wrench MPC's but the control horizon: Nc = 3 (7 x 3 = 21 QP unknowns,
  /// about the wrench MPC's 20) instead of 5 (35 unknowns). Measured in mpc_bench on the hover
  /// (docs/benchmarks.md): step median 2.3x the wrench MPC's with Nc = 5, 1.09x with Nc = 3.
  ThrusterMpcSettings() { Nc = kThrusterMpcNc; }

  /// Cost of moving one thruster by its full capacity within a sample (Rv above). 0 is allowed
  /// only when B has full column rank (no redundant thrusters).
  double thruster_weight = kThrusterMpcWeight;

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    MpcSettings::fields(s, v);
    v.number("thruster_weight", s.thruster_weight, Range::closed(0.0, 1e9));
  }
  /// Throws SettingError naming the field.
  void validate() const;
};

/// What the thruster MPC needs to know of its thrusters: their allocation matrix and limits.
/// Usually from a layout (from_layout); given directly for a layout no set of [[thruster]]
/// entries can describe (e.g. the identity on X Y Z N, the cross-check with the wrench MPC).
struct ThrusterSet {
  Eigen::Matrix<double, 4, Eigen::Dynamic> B;  ///< rows X Y Z N, tau = B f
  Eigen::VectorXd lower;          ///< N, -max_reverse (<= 0)
  Eigen::VectorXd upper;          ///< N, max_forward (> 0)
  Eigen::VectorXd rate;           ///< N/s, largest |change| of the command; 0 = none given
  Eigen::VectorXd time_constant;  ///< s, first-order lag (0 = ideal)
  std::vector<std::string> names;

  /// Rows X Y Z N of layout.matrix(), limits, Thruster::rate() and time constants. Throws
  /// SettingError for an invalid layout.
  static ThrusterSet from_layout(const ThrusterLayout& layout);
  [[nodiscard]] Eigen::Index size() const noexcept { return B.cols(); }
  /// At least one thruster, consistent sizes, finite, lower <= 0 < upper, rate and time constant
  /// >= 0. Throws SettingError (key "thrusters...").
  void validate() const;
  /// The time constant of the wrench lag the model uses: the common one, else the mean.
  [[nodiscard]] double model_time_constant() const noexcept;
  /// True when every thruster has the same time constant (the wrench lag is then exact).
  [[nodiscard]] bool equal_time_constants() const noexcept;
};

class ThrusterMpcController final : public Controller {
 public:
  /// The thrusters of model->vehicle().thruster_layout; SettingError ("thruster") when the vehicle
  /// has none, or on bad settings. Allocates every buffer.
  ThrusterMpcController(std::shared_ptr<const VehicleModel> model, double Ts, const ThrusterMpcSettings& settings = {});
  ThrusterMpcController(std::shared_ptr<const VehicleModel> model, double Ts, ThrusterSet thrusters,
                        const ThrusterMpcSettings& settings = {});
  /// Owns a copy of the model.
  ThrusterMpcController(VehicleModel model, double Ts, const ThrusterMpcSettings& settings = {})
      : ThrusterMpcController(std::make_shared<const VehicleModel>(std::move(model)), Ts, settings) {}

  [[nodiscard]] std::string_view name() const noexcept override { return "thruster-mpc"; }
  void warm_up(const Measurement& m, const Vec4& reference, const ReferencePreview* preview) const override {
    warm_up_copy(*this, m, reference, preview);
  }
  void prepare() noexcept override { core_.prepare(model()); }
  [[nodiscard]] Vec4 output_estimate() const noexcept override { return core_.estimator().estimate().segment<4>(kXi); }
  [[nodiscard]] int preview_samples() const noexcept override { return s_.preview ? s_.Np : 0; }
  [[nodiscard]] Vec4 step_anticipation() const noexcept override { return s_.step_lead(sample_time()); }
  /// f of the last step (or of reset()), one per thruster, N.
  [[nodiscard]] std::span<const double> thruster_command() const noexcept override {
    return {core_.input().data(), static_cast<std::size_t>(core_.input().size())};
  }
  /// Efficiencies (size = number of thrusters, finite; clamped into [0, 1]); a call of another
  /// size or with a non-finite entry is ignored. Effective from the next step.
  void set_thruster_health(std::span<const double> efficiency) noexcept override;

  using State = IncrementalMpc::State;
  [[nodiscard]] State state() const { return core_.state(); }
  bool restore(const State& s) noexcept;

  // Inspection (tests, benchmarks).
  [[nodiscard]] const ThrusterMpcSettings& settings() const noexcept { return s_; }
  [[nodiscard]] const ThrusterSet& thrusters() const noexcept { return thr_; }
  [[nodiscard]] Eigen::Index num_thrusters() const noexcept { return thr_.size(); }
  [[nodiscard]] const Eigen::VectorXd& health() const noexcept { return health_; }
  /// B diag(health): the input matrix of the model now.
  [[nodiscard]] const IncrementalMpc::InputMatrix& allocation_matrix() const noexcept { return core_.input_matrix(); }
  /// Bounds on f now (limits x thrust_margin; [0, 0] for a lost thruster), and on |df| per sample.
  [[nodiscard]] const Eigen::VectorXd& f_min() const noexcept { return core_.qp().v_min(); }
  [[nodiscard]] const Eigen::VectorXd& f_max() const noexcept { return core_.qp().v_max(); }
  [[nodiscard]] const Eigen::VectorXd& df_max() const noexcept { return core_.qp().dv_max(); }
  /// Rv (see above), n x n.
  [[nodiscard]] const Eigen::MatrixXd& input_weight() const noexcept { return core_.qp().input_weight(); }
  [[nodiscard]] const IncrementalMpc& core() const noexcept { return core_; }
  [[nodiscard]] bool models_lag() const noexcept { return core_.models_lag(); }
  [[nodiscard]] Vec8 estimate() const noexcept { return core_.estimator().vehicle_state(); }
  [[nodiscard]] const Estimator* state_estimator() const noexcept override { return &core_.estimator(); }

 private:
  Vec4 on_reset(const Vec8& x0, const Vec4& u0) override;
  [[nodiscard]] StepResult compute(const Measurement& m, const Vec4& reference) noexcept override {
    return core_.step(model(), m, reference, nullptr);
  }
  [[nodiscard]] StepResult compute_with_preview(const Measurement& m, const Vec4& reference,
                                                const ReferencePreview& preview) noexcept override {
    return core_.step(model(), m, reference, s_.preview ? &preview : nullptr);
  }
  /// B diag(health), the bounds and Rv from health_; into the core. No allocation.
  void apply_health() noexcept;

  ThrusterMpcSettings s_;
  ThrusterSet thr_;
  IncrementalMpc core_;
  Eigen::VectorXd health_;      ///< n
  Eigen::VectorXd f_lo_, f_hi_, df_;  ///< n: limits (with the margin) and rate per sample
  Eigen::VectorXd lo_, hi_;     ///< n, bounds in force
  Eigen::VectorXd reg_;         ///< n: thruster_weight / c_i^2
  IncrementalMpc::InputMatrix B_eff_, RB_;  ///< 4 x n
  Eigen::MatrixXd Rv_;          ///< n x n
};

}  // namespace uuvmpc
