#pragma once
// The QP study: how good is Hildreth's answer on the QPs the MPC actually poses?
//
// 1. Closed-loop manoeuvres (scenario files: by default hover, depth and heading) with the
//    scenario's MpcSettings, the loop driven by the exact active-set solver, so that the
//    trajectory - and therefore the sequence of QPs - is the exact MPC's. After every step the QP
//    of that sample (E, f, M, gamma) is copied from the controller.
// 2. Every recorded QP is solved by an exact reference (active set, cold) and by each solver
//    configuration: Hildreth textbook (38 sweeps, delta-lambda rule), Hildreth with the KKT rule
//    and caps 500 / 2000 / 10000, and the active-set solver, each cold and warm-started from its
//    own answer of the previous sample (as MpcController does by default); Hildreth default and
//    the active set also from that answer shifted one move forward (warm_start = "shifted").
// 3. Per configuration: cap hits, "solved" answers that are not optimal, the error of the first
//    move dU[0:4] (what is applied) relative to the dU limit of each DOF, constraint violation,
//    iterations and solve time.
//
// Not real-time code: it allocates freely.
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/qp/hildreth.hpp"
#include "uuvmpc/study/scenario.hpp"

namespace uuvmpc {

/// An answer counts as optimal when every entry of dU is within this fraction of its DOF's dU
/// limit of the exact answer.
inline constexpr double kQpStudyOptimalTolerance = 1e-6;
/// First-move errors above this fraction of the dU limit are counted separately (they are visible
/// in the applied command).
inline constexpr double kQpStudyVisibleError = 0.01;

struct RecordedQp {
  int manoeuvre = 0;
  int sample = 0;
  double t = 0.0;
  Eigen::MatrixXd H;
  Eigen::VectorXd f;
  Eigen::MatrixXd A;
  Eigen::VectorXd b;
  Eigen::VectorXd applied;  ///< the loop's dU (active set, warm-started by the controller)
  // Exact reference (active set, cold).
  Eigen::VectorXd x_exact;
  double objective_exact = 0.0;
  int active_exact = 0;
};

struct QpStudyManoeuvre {
  std::string name;
  Vec4 reference = Vec4::Zero();  ///< the final reference, [xi eta zeta psi]
  int samples = 0;
  int steps_not_ok = 0;
  Vec4 final_position = Vec4::Zero();
};

struct QpSolverConfiguration {
  std::string name;
  std::string solver;  ///< "hildreth" | "active_set"
  qp::HildrethSettings hildreth;
  bool warm = false;
  bool shifted = false;  ///< warm: the previous multipliers moved one move forward (MpcSettings' kShifted)
};

struct QpStudyStats {
  int qps = 0;
  int with_active = 0;  ///< answers with some lambda_i > 0
  int cap_hit = 0;
  int solved = 0;
  int solved_not_optimal = 0;
  int visible = 0;  ///< first-move error > kQpStudyVisibleError
  int infeasible_or_invalid = 0;
  std::vector<double> first_move_error;
  std::vector<double> move_error;  ///< whole dU
  std::vector<int> iterations;
  double max_violation = 0.0;
  double objective_excess_max = 0.0;  ///< (J - J*) / max(1, |J*|)
  double time_sum_s = 0.0;
};

struct QpStudyResult {
  std::string vehicle;
  MpcSettings settings;  ///< of the first manoeuvre (the loop's solver: active set)
  double sample_time = 0.0;
  double duration = 0.0;  ///< simulated per manoeuvre, s
  Vec4 du_max = Vec4::Zero();
  Eigen::Index n = 0, m = 0;
  std::vector<QpStudyManoeuvre> manoeuvres;
  std::vector<RecordedQp> qps;
  int with_active_exact = 0;
  // Quality of the exact reference.
  int reference_not_solved = 0;
  double reference_violation = 0.0, reference_stationarity = 0.0, reference_complementarity = 0.0;
  double loop_applied_error = 0.0;
  struct Row {
    QpSolverConfiguration configuration;
    QpStudyStats all, active;  ///< over every QP, and over those active at the exact optimum
  };
  std::vector<Row> rows;
};

/// The configurations measured, in table order.
std::vector<QpSolverConfiguration> qp_study_configurations();

/// The manoeuvres or the duration a study was given cannot be studied (the caller's input, not a
/// setting of a scenario: those are SettingError).
class QpStudyInputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Runs the study on the manoeuvres (each simulated for `duration` s with its own scenario's plant
/// and loop, scenario_plant; they must share the MPC's sizes). Throws QpStudyInputError for no
/// manoeuvres, a duration shorter than a sample, a scenario with thruster-level actuation, or
/// manoeuvres of different QP sizes.
QpStudyResult run_qp_study(const std::vector<Scenario>& manoeuvres, double duration);

/// Median and maximum of a sample (0 when empty).
double median_of(std::vector<double> v);
double maximum_of(const std::vector<double>& v);

}  // namespace uuvmpc
