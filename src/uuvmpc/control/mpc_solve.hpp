#pragma once
// The QP of a sample (control/mpc_qp.hpp) solved: by Hildreth's procedure (the paper's) or the
// exact dual active-set solver, from the warm start of MpcSettings::warm_start. Every answer is
// verified (finite, feasible, and for Hildreth complementary) before it is applied; Hildreth stops
// at a sweep cap, and an unconverged answer is never applied silently: by default the exact
// solver answers instead and the step status says so (kQpFallback; MpcSettings::on_unconverged).
#include <Eigen/Core>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/control/mpc_qp.hpp"
#include "uuvmpc/control/mpc_settings.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"

namespace uuvmpc {

/// WarmStart::kShifted: the multipliers of the four row groups [-C2; C2; -I; I] (nu Nc rows each,
/// the first 4 nu Nc rows of lambda) moved one move forward, the last move's zero; other rows
/// (soft output limits) are left as they are.
void shift_multipliers(Eigen::Ref<Eigen::VectorXd> lambda, int nu, int nc) noexcept;

/// A QP answer fit to apply: finite, feasible to 1e-6 of the largest bound in gamma, and (when
/// check_complementarity, for Hildreth's answers) complementary to 1e-9 of the cost scale.
[[nodiscard]] bool verified_optimal(const qp::QpResult& r, bool check_complementarity,
                                    const Eigen::VectorXd& gamma) noexcept;

class MpcSolver {
 public:
  /// What changes from sample to sample.
  struct State {
    Eigen::VectorXd lambda_prev;  ///< the last applied answer's multipliers (the warm start)
    Eigen::VectorXd dU;           ///< the moves applied (zero when the command was held)
    bool last_qp_unconstrained = false;  ///< the last QP solved had no active constraint
  };

  /// Solvers for the QPs of `qp` (its sizes), nu decision variables per sample; with constant
  /// constraints their row data is prepared now. Allocates every buffer.
  MpcSolver(const MpcSettings& s, const MpcQp& qp, int nu);

  /// Back to a cold start, no moves. No allocation.
  void reset() noexcept;
  /// Between samples (IncrementalMpc::prepare): the primary solver factorises qp's E, and
  /// prepares for active constraints unless the last QP had none (near a settled operating point
  /// the next one will not either) or the constraints follow Phi. No allocation.
  void prepare(const MpcQp& qp) noexcept;
  /// Solves qp with the primary solver, the fallback as MpcSettings::on_unconverged says; the
  /// answer to apply is in moves() (zero when the command is to be held). No allocation.
  [[nodiscard]] StepStatus solve(const MpcQp& qp, StepInfo& info) noexcept;
  /// Replaces the moves to apply (a verified answer of SaturationPriority's stages).
  void set_moves(const Eigen::VectorXd& dU) noexcept { run_.dU = dU; }

  [[nodiscard]] const Eigen::VectorXd& moves() const noexcept { return run_.dU; }
  [[nodiscard]] const State& state() const noexcept { return run_; }
  /// False (and no change) for a state of other sizes; allocates nothing otherwise.
  bool restore(const State& s) noexcept;

 private:
  /// The solver of MpcSettings::solver (Hildreth's fallback is the active set).
  qp::QpSolver& primary_solver() noexcept {
    return choice_ == QpSolverChoice::kHildreth ? static_cast<qp::QpSolver&>(hildreth_)
                                                : static_cast<qp::QpSolver&>(active_set_);
  }
  /// One solve of qp by `solver` (M as prepared when constant).
  static qp::QpStatus solve_on(qp::QpSolver& solver, const MpcQp& qp) noexcept;

  QpSolverChoice choice_;
  UnconvergedPolicy on_unconverged_;
  WarmStart warm_start_;
  int nu_, nc_;
  qp::HildrethSolver hildreth_;
  qp::ActiveSetSolver active_set_;
  State run_;
};

}  // namespace uuvmpc
