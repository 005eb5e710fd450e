#pragma once
// Constrained discrete-time MPC of the paper (eqs. 6-15, Liuping Wang's formulation), on the
// time-variant model of eq. 5, optionally with the thrusters' first-order lag in the model.
//
// Each sample k, with measurement y(k) = [xi eta zeta psi] and reference r:
//  1. Re-linearise: the quasi-LPV A(x^), B at the estimator's prediction x^(k|k-1) (eq. 5; or once, at
//     reset, with Linearisation::kFixed) and discretise by exact ZOH over Ts -> Am, Bm.
//     With actuator_model = "lag" and a vehicle time constant tau > 0, the model state is
//     z = [x; T] (n = 12), T the delivered thrust, T' = (u - T)/tau, and the input is the
//     COMMANDED thrust u (model/discretise.hpp, ActuatedModel); otherwise z = x (n = 8), the
//     paper's model, in which the command acts at once.
//  2. Augmented incremental model (eqs. 6-7), x_a(k) = [z^(k) - z^(k-1); y(k)] (n + 4 states).
//     The integrator on y gives offset-free tracking of constant references; constant terms of the
//     model (net buoyancy) and constant disturbances (current) cancel in the increments.
//  3. Prediction (eqs. 8-10): Y = F x_a + Phi dU over Np samples, dU over Nc samples
//     (MpcPrediction, control/mpc_prediction.hpp).
//  4. Cost (eqs. 12-14) and 5. constraints (eq. 15) on the commanded thrust, with the soft output
//     limits (MpcQp, control/mpc_qp.hpp); solved by Hildreth's procedure or the exact active-set
//     solver, verified, with the fallback (MpcSolver, control/mpc_solve.hpp); the saturation
//     priority and its lexicographic stages (MpcSupervisor, control/mpc_supervisor.hpp).
//  6. Receding horizon: u(k) = u(k-1) + dU[0:4]; the estimator (the paper's eq. 11 observer
//     made a multi-rate Kalman filter on z, the thruster lag and a slow force per DOF, fed by
//     the declared sensors: control/estimator.hpp, docs/estimation.md) corrected z^(k|k) with
//     this sample's readings after steps 1-2 and before the QP, and now predicts z^(k+1|k).
//
// IncrementalMpc composes these parts with the estimator; MpcController is the wrench MPC on it.
#include <array>
#include <memory>
#include <optional>
#include <string_view>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/control/estimator.hpp"
#include "uuvmpc/control/mpc_prediction.hpp"
#include "uuvmpc/control/mpc_qp.hpp"
#include "uuvmpc/control/mpc_rti.hpp"
#include "uuvmpc/control/mpc_settings.hpp"
#include "uuvmpc/control/mpc_solve.hpp"
#include "uuvmpc/control/mpc_supervisor.hpp"
#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/dynamics.hpp"

namespace uuvmpc {

/// What the MPC planned at its last step: the QP's moves applied over the whole horizon, and the
/// outputs its own prediction expects from them (the LPV model of eq. 10, Y = F x_a + Phi dU, or
/// the nonlinear MPC's linearisation along its plan, control/mpc_rti.hpp).
struct MpcPlan {
  bool valid = false;             ///< the step solved a QP whose moves were applied
  Vec16 start = Vec16::Zero();    ///< z^(k|k) = [x (8); T (4, the delivered thrust); d (4)] it starts from
  Eigen::MatrixXd thrust;         ///< Np x 4: the wrench u(k) .. u(k+Np-1), N and N m (held after Nc)
  Eigen::MatrixXd outputs;        ///< Np x 4: the predicted [xi eta zeta psi] at k+1 .. k+Np
  Eigen::VectorXd previous_input; ///< v(k-1), the decision variables the moves start from (nu)
  Eigen::VectorXd moves;          ///< dU: the QP's moves (nu Nc), v(k+j) = v(k-1) + dU_0 + ... + dU_j
};

/// Steps 1-6 above for a general input: the QP's decision variables v (nu of them per sample)
/// enter the model's thrust input through a 4 x nu input matrix G, u = G v (N, N*m). The
/// prediction then uses Ba G in place of Ba (Phi(i, j) = Ca Aa^(i-j) Ba G), the input weight is
/// an nu x nu matrix Rv (Rbar = I_Nc (x) Rv), and the constraints of eq. 15 are on v:
///   v_min <= v <= v_max,  |dv| <= dv_max  (per decision variable, over the control horizon).
/// The estimator still sees the wrench u = G v it is told was commanded. MpcController is this
/// with v = u, G = I, Rv = diag(R); ThrusterMpcController (control/thruster_mpc.hpp) has v = f,
/// the thruster forces, and G = B_alloc. Owned by those controllers; the vehicle model is passed
/// to each call (the controller owns it).
///
/// The settings, sizes, weights and limits are set at construction (and by the set_* calls);
/// what changes from sample to sample is the run state below (state() / restore()); the parts'
/// buffers are derived from these two.
class IncrementalMpc {
 public:
  using InputMatrix = MpcPrediction::InputMatrix;
  /// Step 1's model: the one in use and how it was made.
  struct Linearised {
    ActuatedModel fixed_model;
    ActuatedModel model;      ///< the model in use (time-variant: of the last re-linearisation)
    Mat8 linearised_A = Mat8::Zero();  ///< A(x_lin) it was built from
    bool linearised = false;  ///< model and linearised_A are set (time-variant)
    bool relinearised_pending = false;  ///< prepare() re-linearised for the next step
  };
  /// The run state: everything a step reads that an earlier step wrote.
  struct State {
    Estimator::State estimator;
    Eigen::VectorXd v_prev;
    Vec4 output_bias = Vec4::Zero();  ///< b of MpcSettings::output_filter_time
    Linearised linearisation;
    MpcSolver::State solver;
    MpcSupervisor::State supervisor;
  };

  /// Validates the settings (SettingError) and allocates every buffer. G starts as the identity
  /// (nu = 4) or zero; Rv as zero; the limits as +-infinity: the owner sets them.
  IncrementalMpc(const VehicleModel& model, double Ts, const MpcSettings& settings, int nu);

  // Set-up; no allocation (the sizes are fixed at construction).
  void set_input_matrix(const InputMatrix& G) noexcept;
  void set_input_weight(const Eigen::MatrixXd& Rv) noexcept { qp_.set_input_weight(Rv); }
  /// Replaces the output weights Q (every Qbar block; SaturationPriority scales from these).
  void set_output_weight(const Vec4& Q) noexcept;
  /// MpcSettings::noise_budget: lowers each output's weight until the thrust noise that the
  /// declared sensor noise causes in the linear loop at `x0` (control/linear_loop.hpp) is at most
  /// budget x u_max per DOF (`u_max` the wrench limits; at most 16 rounds). Returns the predicted
  /// thrust noise. Not real-time (allocates).
  Vec4 fit_output_weight_to_noise(const VehicleModel& model, const Vec8& x0, double budget, const Vec4& u_max);
  /// MpcSettings::preview_time when it is not given: per output, the longest preview (in samples,
  /// 1 .. Np) at which a unit step previewed from Np samples ahead moves the output of the
  /// unconstrained linear loop at `x0` (the nominal model, the receding first move, the reference
  /// trajectory) the wrong way by at most kPreviewWrongWay before the step. Sets it (s) and
  /// returns it. Not real-time (allocates).
  Vec4 fit_preview_time(const VehicleModel& model, const Vec8& x0);
  static constexpr double kPreviewWrongWay = 1e-3;
  /// fit_output_weight_to_noise lowers no weight below this fraction of its start, and keeps the
  /// loop's slowest pole inside this radius.
  static constexpr double kNoiseFitFloor = 1e-3;
  static constexpr double kNoiseFitMaxPole = 0.999;
  void set_limits(const Eigen::VectorXd& v_min, const Eigen::VectorXd& v_max, const Eigen::VectorXd& dv_max) noexcept {
    qp_.set_limits(v_min, v_max, dv_max);
  }

  /// z^ = [x0; G v0] with v0 clipped to the limits; returns the wrench G v0. Not real-time.
  Vec4 reset(const VehicleModel& model, const Vec8& x0, const Eigen::VectorXd& v0);
  /// One sample (steps 1-6); the StepResult's command is the wrench G v(k), input() is v(k).
  [[nodiscard]] StepResult step(const VehicleModel& model, const Measurement& m, const Vec4& reference,
                                const ReferencePreview* preview) noexcept;
  /// Between samples (Controller::prepare): what the next step() would do before it reads its
  /// measurement, at the estimate x^(k) the last step left: re-linearise (or keep) and
  /// discretise, F and Phi, E and the QP solver's factor of it. The next step() finds it done
  /// (for this estimate and model; reset() and restore() drop it) and answers bit for bit as it
  /// would have without. No allocation.
  void prepare(const VehicleModel& model) noexcept;
  [[nodiscard]] State state() const;
  /// False (and no change) for a state of other sizes; allocates nothing otherwise.
  bool restore(const State& s) noexcept;
  /// Sets v_prev(i) (e.g. 0 for a lost thruster) and the wrench that follows. No allocation.
  void set_previous_input(Eigen::Index i, double value) noexcept;

  /// The plan of the last step (MpcPlan). Allocates (not real-time).
  [[nodiscard]] MpcPlan plan() const;
  /// The nonlinear prediction (formulation = "rti"), else null.
  [[nodiscard]] const RtiPrediction* rti() const noexcept { return rti_ ? &*rti_ : nullptr; }
  /// The QPs solved by the last step's SQP iterations (1 for the RTI and the LPV MPC).
  [[nodiscard]] int last_iterations() const noexcept { return iterations_; }

  /// The prediction (F, Phi) of the discrete model md with this controller's sizes and input
  /// matrix, e.g. at an operating point for the linear loop (control/linear_loop.hpp). Allocates.
  [[nodiscard]] MpcPrediction prediction_at(const ActuatedModel& md) const;

  [[nodiscard]] const MpcSettings& settings() const noexcept { return s_; }
  [[nodiscard]] int inputs() const noexcept { return nu_; }
  [[nodiscard]] bool models_lag() const noexcept { return lag_; }
  /// n: 12 with the lag (z = [x; T]), else 8; the augmented state has n + 4.
  [[nodiscard]] int model_states() const noexcept { return nz_; }
  [[nodiscard]] const Estimator& estimator() const noexcept { return estimator_; }
  [[nodiscard]] const InputMatrix& input_matrix() const noexcept { return prediction_.input_matrix(); }
  [[nodiscard]] const Eigen::VectorXd& input() const noexcept { return v_prev_; }
  [[nodiscard]] const Vec4& command() const noexcept { return u_prev_; }
  [[nodiscard]] const Eigen::VectorXd& augmented_state() const noexcept { return xa_; }

  // The parts, as the last step (or prepare()) left them.
  [[nodiscard]] const MpcPrediction& prediction() const noexcept { return prediction_; }
  [[nodiscard]] const MpcQp& qp() const noexcept { return qp_; }
  [[nodiscard]] const MpcSolver& solver() const noexcept { return solver_; }
  [[nodiscard]] const MpcSupervisor& supervisor() const noexcept { return supervisor_; }

 private:
  /// Step 1: the model in use at the estimate zhat (re-linearised unless kept; the fixed model);
  /// false when it is not finite. Sets relinearised_pending when it re-linearised.
  bool linearise(const VehicleModel& model, const Vec12& zhat) noexcept;
  /// prepare() ran for this estimate and model since the last step, reset() or restore().
  [[nodiscard]] bool prepared_for(const VehicleModel& model, const Vec16& zhat) const noexcept;
  /// F and Phi of the model in use, unless they are current (E is stale then).
  void update_prediction() noexcept;
  /// The nonlinear MPC's preparation at the estimate z (control/mpc_rti.hpp): the last plan's
  /// moves shifted by one, rolled out from z, Phi along them. False when not finite.
  bool prepare_rti(const VehicleModel& model, const Vec16& z) noexcept;
  /// SQP iterations 2 .. max_iterations from the corrected estimate z, after the first QP's
  /// verified answer (RtiSettings). Returns the status of the answer left in solver_.
  StepStatus iterate_sqp(const VehicleModel& model, const Vec16& z, StepStatus status, StepInfo& info) noexcept;
  /// The nonlinear cost of moves x ([dU; eps], eps recomputed) whose outputs are Y. No allocation.
  double nonlinear_cost(const Eigen::VectorXd& Y, Eigen::VectorXd& x) const noexcept;

  // Constants.
  MpcSettings s_;
  double Ts_;
  int nu_;
  bool lag_ = false;
  int nz_ = 8;

  // The parts.
  Estimator estimator_;
  MpcPrediction prediction_;
  MpcQp qp_;
  MpcSolver solver_;
  MpcSupervisor supervisor_;
  std::optional<RtiPrediction> rti_;  ///< formulation = "rti"

  // Run state (with the estimator's, the solver's and the supervisor's: State).
  Eigen::VectorXd v_prev_;  ///< nu
  Vec4 output_bias_ = Vec4::Zero();
  Linearised lin_;
  // The vehicle model lin_ was linearised from (relinearise_tolerance); reset() and a numerical
  // error drop the linearisation.
  const VehicleModel* linearised_vehicle_ = nullptr;

  // Derived from the above, or work of one step.
  Vec4 u_prev_ = Vec4::Zero();  ///< G v_prev
  Eigen::VectorXd v_;           ///< nu
  Eigen::VectorXd xa_;          ///< n + 4
  // F and Phi stay those of lin_.model while it is kept; a re-linearisation, reset(), restore()
  // and set_input_matrix() drop them.
  bool prediction_current_ = false;
  // prepare(): done for the estimate prepared_zhat_ of the vehicle prepared_vehicle_; a
  // re-linearisation by prepare() is reported by the step that uses it.
  bool prepared_ = false;
  Vec16 prepared_zhat_ = Vec16::Zero();
  const VehicleModel* prepared_vehicle_ = nullptr;
  // The nonlinear MPC's work: the shifted plan, the free response, the start it was rolled out
  // from, the line search's trial moves and outputs, the offset of the used outputs.
  Eigen::VectorXd moves_lin_;  ///< nu Nc
  Eigen::VectorXd free_;       ///< 4Np
  Vec16 rti_start_ = Vec16::Zero();
  Eigen::VectorXd trial_;      ///< nu Nc + slacks
  Eigen::VectorXd trial_y_;    ///< 4Np
  Eigen::VectorXd step_dir_;   ///< nu Nc + slacks
  Eigen::VectorXd work_nv_;    ///< nu Nc + slacks
  Vec4 y_offset_ = Vec4::Zero();
  bool rti_relinearised_ = false;  ///< prepare_rti() took new sensitivities for the next step
  int iterations_ = 0;
  // The plan of the last step (MpcPlan).
  bool plan_valid_ = false;
  Vec16 plan_start_ = Vec16::Zero();
  Eigen::VectorXd plan_v_prev_;  ///< nu
  Eigen::VectorXd plan_moves_;   ///< nu Nc
  Eigen::VectorXd plan_outputs_; ///< 4Np
};

class MpcController final : public Controller {
 public:
  /// Allocates every buffer for the horizons; throws SettingError on bad settings.
  MpcController(std::shared_ptr<const VehicleModel> model, double Ts, const MpcSettings& settings = {});
  /// Owns a copy of the model.
  MpcController(VehicleModel model, double Ts, const MpcSettings& settings = {})
      : MpcController(std::make_shared<const VehicleModel>(std::move(model)), Ts, settings) {}

  [[nodiscard]] std::string_view name() const noexcept override { return "mpc"; }
  void warm_up(const Measurement& m, const Vec4& reference, const ReferencePreview* preview) const override {
    warm_up_copy(*this, m, reference, preview);
  }
  void prepare() noexcept override { core_.prepare(model()); }
  /// The estimator's outputs: an invalid channel is predicted through.
  [[nodiscard]] Vec4 output_estimate() const noexcept override { return core_.estimator().estimate().segment<4>(kXi); }
  /// Np when settings().preview, else 0.
  [[nodiscard]] int preview_samples() const noexcept override { return core_.settings().preview ? core_.settings().Np : 0; }
  [[nodiscard]] Vec4 step_anticipation() const noexcept override { return core_.settings().step_lead(sample_time()); }

  /// What changes from sample to sample: save with state(), go back with restore() (e.g. to
  /// replay a window of samples in a benchmark). restore() allocates nothing for a state of
  /// this controller's sizes and returns false (changing nothing) for one of other sizes. With
  /// formulation = "rti" the sensitivities kept by relinearise_tolerance are not part of the
  /// state: the first sample after a restore takes new ones, so a replay repeats the original
  /// bit for bit only with relinearise_tolerance = 0 (else to within that tolerance's effect).
  using State = IncrementalMpc::State;
  [[nodiscard]] State state() const { return core_.state(); }
  bool restore(const State& s) noexcept;

  [[nodiscard]] const MpcSettings& settings() const noexcept { return core_.settings(); }
  [[nodiscard]] const Estimator& estimator() const noexcept { return core_.estimator(); }
  [[nodiscard]] const Estimator* state_estimator() const noexcept override { return &core_.estimator(); }
  /// The formulation and its parts (analysis: control/linear_loop.hpp).
  [[nodiscard]] const IncrementalMpc& core() const noexcept { return core_; }
  // The QP of the last step (the QP study records them).
  [[nodiscard]] const Eigen::MatrixXd& qp_hessian() const noexcept { return core_.qp().hessian(); }
  [[nodiscard]] const Eigen::VectorXd& qp_linear() const noexcept { return core_.qp().linear(); }
  [[nodiscard]] const Eigen::MatrixXd& qp_constraints() const noexcept { return core_.qp().constraints(); }
  [[nodiscard]] const Eigen::VectorXd& qp_bounds() const noexcept { return core_.qp().bounds(); }
  [[nodiscard]] const Eigen::VectorXd& last_move_sequence() const noexcept { return core_.solver().moves(); }
  /// The last step's plan (MpcPlan). Allocates.
  [[nodiscard]] MpcPlan plan() const { return core_.plan(); }
  /// The thrust-rate limit per sample (N, N*m).
  [[nodiscard]] Vec4 du_max() const noexcept { return core_.qp().dv_max(); }

 private:
  Vec4 on_reset(const Vec8& x0, const Vec4& u0) override;
  [[nodiscard]] StepResult compute(const Measurement& m, const Vec4& reference) noexcept override {
    return core_.step(model(), m, reference, nullptr);
  }
  [[nodiscard]] StepResult compute_with_preview(const Measurement& m, const Vec4& reference,
                                                const ReferencePreview& preview) noexcept override {
    return core_.step(model(), m, reference, core_.settings().preview ? &preview : nullptr);
  }

  IncrementalMpc core_;
};

}  // namespace uuvmpc
