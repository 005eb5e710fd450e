// The nonlinear MPC's SQP (formulation = "rti", rti.max_iterations > 1; control/mpc_rti.hpp)
// against IPOPT on the same optimal control problem, independently of the library's
// sensitivities.
//
// At a sample of a closed loop the controller's plan gives the OCP's data (its start, previous
// input and moves; Rs, Qbar, Rv and the limits from its QP); this file rolls the discrete map of
// control/mpc_rti.hpp out itself (RK4 `substeps` per sample on x' = f(x, T(t) + d_b(psi)), f =
// VehicleModel::derivative, T(t) = u + (T0 - u) exp(-t / tau) at the stage times), takes
// Phi = dY/dU by central differences of that roll-out, and hands the OCP (cost eq. 13 with the
// soft depth limits' slacks, the constraints of eq. 15, the soft rows zeta_t(dU) - eps <= bound)
// to IPOPT (Ipopt::TNLP, limited-memory Hessian), started from rest. The SQP's moves and cost
// must be IPOPT's.
//
// Where the OCP has several local minima the two need not meet: with the default exact penalty
// (1e5 per m) and a dive that cannot stop above the limit, the optimum brakes the descent by
// moving sideways (the crossflow drag Zww w sqrt(v^2 + w^2) of eq. 4 grows with the sway speed),
// to either side; the SQP, warm-started from its last plan, takes one, IPOPT from rest may stop
// at the symmetric stationary point or take another (docs/mpc.md). The soft-limit case below
// trades the depth error against the slack (penalty 100 per m) instead.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "support/open_water.hpp"
#include "support/vehicles.hpp"
#include "uuvmpc/control/mpc.hpp"
#include "uuvmpc/sim/plant.hpp"

namespace uuvmpc {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kTs = 0.5;
constexpr double kDeg = std::numbers::pi / 180.0;

MpcSettings sqp_settings() {
  MpcSettings s;
  s.formulation = MpcFormulation::kRti;
  s.rti.max_iterations = 100;
  s.rti.tolerance = 1e-12;
  return s;
}

/// The OCP of one sample as the controller posed it (control/mpc_rti.hpp, control/mpc_qp.hpp).
struct Ocp {
  int np = 0, nc = 0, nu = 4, substeps = 1;
  double Ts = kTs, tau = 0.0;
  bool lag = false;
  Vec16 z0 = Vec16::Zero();  ///< [x (8); T (4); d (4)]
  VectorXd v_prev, Rs, Qbar, v_min, v_max, dv_max;
  MatrixXd Rv;
  double penalty = 0.0, slack_weight = 0.0;
  std::vector<std::pair<double, double>> soft;  ///< per soft bound: sign (+1 upper), bound (m)
  [[nodiscard]] int moves() const { return nu * nc; }
  [[nodiscard]] int slacks() const { return static_cast<int>(soft.size()); }
};

Ocp ocp_of(const MpcController& mpc, const VehicleModel& model) {
  const IncrementalMpc& core = mpc.core();
  const MpcSettings& s = mpc.settings();
  const MpcPlan plan = mpc.plan();
  Ocp o;
  o.np = s.Np;
  o.nc = s.Nc;
  o.nu = core.inputs();
  o.substeps = s.rti.substeps;
  o.Ts = mpc.sample_time();
  o.lag = core.models_lag();
  o.tau = model.vehicle().thrusters.time_constant;
  o.z0 = plan.start;
  o.v_prev = plan.previous_input;
  o.Rs = core.qp().reference();
  o.Qbar = core.qp().horizon_output_weight();
  o.Rv = core.qp().input_weight();
  o.v_min = core.qp().v_min();
  o.v_max = core.qp().v_max();
  o.dv_max = core.qp().dv_max();
  const OutputLimits& ol = s.output_limits;
  o.penalty = ol.penalty;
  o.slack_weight = ol.slack_weight;
  if (ol.has_upper()) o.soft.emplace_back(+1.0, ol.upper());
  if (ol.has_lower()) o.soft.emplace_back(-1.0, ol.zeta_min);
  return o;
}

/// The outputs Y (4Np: [xi eta zeta psi] at k+1 .. k+Np) of moves dU, by the discrete map of
/// control/mpc_rti.hpp written out again: per sample `substeps` classical RK4 steps on x with
/// the command u held, the delivered thrust exactly T(t) = u + (T0 - u) exp(-t / tau) at each
/// stage time t from the sample's start (without the lag T = u), and the slow force d
/// (earth-frame north, east; heave, yaw) turned into body axes at the stage's heading.
VectorXd roll_out(const VehicleModel& model, const Ocp& o, const VectorXd& dU) {
  VectorXd Y(kDof * o.np);
  Vec8 x = o.z0.head<8>();
  Vec4 T0 = o.z0.segment<4>(8);
  const Vec4 d = o.z0.tail<4>();
  VectorXd v = o.v_prev;
  const double h = o.Ts / o.substeps;
  const auto rhs = [&](const Vec8& xs, const Vec4& u, double t) {
    const Vec4 T = o.lag ? Vec4(u + (T0 - u) * std::exp(-t / o.tau)) : u;
    const double c = std::cos(xs[kPsi]), s = std::sin(xs[kPsi]);
    const Vec4 d_body(c * d[0] + s * d[1], -s * d[0] + c * d[1], d[2], d[3]);
    return model.derivative(xs, T + d_body);
  };
  for (int t = 0; t < o.np; ++t) {
    if (t < o.nc) v += dU.segment(o.nu * t, o.nu);
    const Vec4 u = v;  // MpcController: u = G v with G = I
    for (int i = 0; i < o.substeps; ++i) {
      const double t0 = i * h;
      const Vec8 k1 = rhs(x, u, t0);
      const Vec8 k2 = rhs(x + 0.5 * h * k1, u, t0 + 0.5 * h);
      const Vec8 k3 = rhs(x + 0.5 * h * k2, u, t0 + 0.5 * h);
      const Vec8 k4 = rhs(x + h * k3, u, t0 + h);
      x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    T0 = o.lag ? Vec4(u + (T0 - u) * std::exp(-o.Ts / o.tau)) : u;
    Y.segment<kDof>(kDof * t) = x.segment<kDof>(kXi);
  }
  return Y;
}

/// The largest violation of soft bound b along Y (>= 0): the slack the cost charges.
double violation(const Ocp& o, const VectorXd& Y, int b) {
  const auto [sign, bound] = o.soft[static_cast<std::size_t>(b)];
  double eps = 0.0;
  for (int t = 0; t < o.np; ++t) eps = std::max(eps, sign * (Y[kDof * t + 2] - bound));
  return eps;
}

/// J = (Rs - Y)^T Qbar (Rs - Y) + dU^T Rbar dU + sum_b (penalty eps_b + slack_weight eps_b^2).
double cost(const Ocp& o, const VectorXd& Y, const VectorXd& dU, const VectorXd& eps) {
  double J = (o.Rs - Y).cwiseAbs2().dot(o.Qbar);
  for (int j = 0; j < o.nc; ++j) {
    const VectorXd m = dU.segment(o.nu * j, o.nu);
    J += m.dot(o.Rv * m);
  }
  for (int b = 0; b < o.slacks(); ++b) J += o.penalty * eps[b] + o.slack_weight * eps[b] * eps[b];
  return J;
}

/// The OCP for IPOPT. Unknowns w = [dU_i / dv_max_i; eps] (moves in units of their rate limit,
/// so that every move's bound is [-1, 1]); constraints: the inputs v(k-1) + dU_0 + ... + dU_j
/// within [v_min, v_max] (eq. 15), then per soft bound and predicted sample
/// sign zeta_t(dU) - eps_b <= sign bound. Gradient and Jacobian from Phi = dY/dw by central
/// differences of roll_out() (step kDiffStep in units of dv_max).
class OcpNlp final : public Ipopt::TNLP {
 public:
  // The map is only once differentiable where a velocity crosses 0 (u|u|, w sqrt(v^2 + w^2) of
  // eq. 4): a difference across such a kink errs by O(step), a smooth one by O(step^2) and the
  // round-off by O(1e-16 / step). 1e-5 puts the moves within 5e-9 of dv_max in all three cases
  // below; a step of 1e-3, even with a fourth-order stencil, left 6e-7 where the dive's plan
  // stops at the depth limit (its heave speed crosses 0 there).
  static constexpr double kDiffStep = 1e-5;

  OcpNlp(const VehicleModel& model, Ocp ocp) : model_(model), o_(std::move(ocp)) {}

  [[nodiscard]] const VectorXd& moves() const { return moves_; }
  [[nodiscard]] double nlp_error() const { return nlp_error_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = o_.moves() + o_.slacks();
    m = o_.moves() + o_.slacks() * o_.np;
    nnz_jac_g = o_.nu * o_.nc * (o_.nc + 1) / 2 + o_.slacks() * o_.np * (o_.moves() + 1);
    nnz_h_lag = 0;  // limited-memory quasi-Newton
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    const int nv = o_.moves();
    for (int i = 0; i < nv; ++i) {
      x_l[i] = -1.0;
      x_u[i] = 1.0;
    }
    for (int i = nv; i < n; ++i) {
      x_l[i] = 0.0;
      x_u[i] = kInfinity;
    }
    for (int j = 0; j < o_.nc; ++j) {
      for (int a = 0; a < o_.nu; ++a) {
        g_l[o_.nu * j + a] = o_.v_min[a] - o_.v_prev[a];
        g_u[o_.nu * j + a] = o_.v_max[a] - o_.v_prev[a];
      }
    }
    for (int b = 0; b < o_.slacks(); ++b) {
      const auto [sign, bound] = o_.soft[static_cast<std::size_t>(b)];
      for (int t = 0; t < o_.np; ++t) {
        g_l[nv + b * o_.np + t] = -kInfinity;
        g_u[nv + b * o_.np + t] = sign * bound;
      }
    }
    return m == nv + o_.slacks() * o_.np;
  }

  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool init_z, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool init_lambda, Ipopt::Number*) override {
    // From rest: no moves, and the slacks their violations there (independent of the SQP).
    if (!init_x || init_z || init_lambda) return false;
    std::fill(x, x + n, 0.0);
    const VectorXd Y = roll_out(model_, o_, VectorXd::Zero(o_.moves()));
    for (int b = 0; b < o_.slacks(); ++b) x[o_.moves() + b] = violation(o_, Y, b) + 1e-3;
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) override {
    evaluate(x, false);
    obj_value = cost(o_, Y_, dU_, eps_);
    return std::isfinite(obj_value);
  }

  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) override {
    evaluate(x, true);
    // dJ/dw = -2 Phi_w^T Qbar (Rs - Y) + 2 D Rbar dU (D = diag(dv_max)); dJ/deps = rho + 2 w eps.
    const VectorXd g = -2.0 * Phi_.transpose() * o_.Qbar.cwiseProduct(o_.Rs - Y_);
    for (int j = 0; j < o_.nc; ++j) {
      const VectorXd r = o_.Rv * dU_.segment(o_.nu * j, o_.nu);
      for (int a = 0; a < o_.nu; ++a) grad_f[o_.nu * j + a] = g[o_.nu * j + a] + 2.0 * o_.dv_max[a] * r[a];
    }
    for (int b = 0; b < o_.slacks(); ++b) grad_f[o_.moves() + b] = o_.penalty + 2.0 * o_.slack_weight * eps_[b];
    return g.allFinite();
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    evaluate(x, false);
    VectorXd v = VectorXd::Zero(o_.nu);
    for (int j = 0; j < o_.nc; ++j) {
      v += dU_.segment(o_.nu * j, o_.nu);
      for (int a = 0; a < o_.nu; ++a) g[o_.nu * j + a] = v[a];
    }
    for (int b = 0; b < o_.slacks(); ++b) {
      const double sign = o_.soft[static_cast<std::size_t>(b)].first;
      for (int t = 0; t < o_.np; ++t) g[o_.moves() + b * o_.np + t] = sign * Y_[kDof * t + 2] - eps_[b];
    }
    return Y_.allFinite();
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index nele_jac, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    const int nv = o_.moves();
    int k = 0;
    if (values == nullptr) {
      for (int j = 0; j < o_.nc; ++j) {
        for (int a = 0; a < o_.nu; ++a) {
          for (int i = 0; i <= j; ++i, ++k) {
            iRow[k] = o_.nu * j + a;
            jCol[k] = o_.nu * i + a;
          }
        }
      }
      for (int b = 0; b < o_.slacks(); ++b) {
        for (int t = 0; t < o_.np; ++t) {
          for (int c = 0; c <= nv; ++c, ++k) {
            iRow[k] = nv + b * o_.np + t;
            jCol[k] = c < nv ? c : nv + b;
          }
        }
      }
      return k == nele_jac;
    }
    evaluate(x, true);
    for (int j = 0; j < o_.nc; ++j) {
      for (int a = 0; a < o_.nu; ++a) {
        for (int i = 0; i <= j; ++i) values[k++] = o_.dv_max[a];
      }
    }
    for (int b = 0; b < o_.slacks(); ++b) {
      const double sign = o_.soft[static_cast<std::size_t>(b)].first;
      for (int t = 0; t < o_.np; ++t) {
        for (int c = 0; c < nv; ++c) values[k++] = sign * Phi_(kDof * t + 2, c);
        values[k++] = -1.0;
      }
    }
    return k == nele_jac && Phi_.allFinite();
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities* cq) override {
    if (status != Ipopt::SUCCESS && status != Ipopt::STOP_AT_ACCEPTABLE_POINT) return;
    nlp_error_ = cq != nullptr ? cq->curr_nlp_error() : std::numeric_limits<double>::quiet_NaN();
    evaluate(x, false);
    moves_ = dU_;
  }

 private:
  static constexpr double kInfinity = 2e19;  // IPOPT's default nlp_upper_bound_inf is 1e19

  /// dU, eps and Y at x (and Phi = dY/dw when `with_phi`), cached while x is the same.
  void evaluate(const Ipopt::Number* x, bool with_phi) {
    const int nv = o_.moves(), n = nv + o_.slacks();
    const Eigen::Map<const VectorXd> w(x, n);
    if (w_.size() != n || w_ != w) {
      w_ = w;
      dU_ = VectorXd(nv);
      for (int i = 0; i < nv; ++i) dU_[i] = o_.dv_max[i % o_.nu] * w[i];
      eps_ = w.tail(o_.slacks());
      Y_ = roll_out(model_, o_, dU_);
      phi_current_ = false;
    }
    if (!with_phi || phi_current_) return;
    Phi_.resize(kDof * o_.np, nv);
    for (int i = 0; i < nv; ++i) {
      VectorXd up = dU_, down = dU_;
      up[i] += kDiffStep * o_.dv_max[i % o_.nu];
      down[i] -= kDiffStep * o_.dv_max[i % o_.nu];
      Phi_.col(i) = (roll_out(model_, o_, up) - roll_out(model_, o_, down)) / (2.0 * kDiffStep);
    }
    phi_current_ = true;
  }

  const VehicleModel& model_;
  Ocp o_;
  VectorXd w_, dU_, eps_, Y_, moves_;
  MatrixXd Phi_;
  bool phi_current_ = false;
  double nlp_error_ = std::numeric_limits<double>::quiet_NaN();
};

/// IPOPT's answer to the OCP.
struct IpoptAnswer {
  VectorXd moves;
  bool solved = false;
  bool acceptable = false;  ///< stopped at acceptable_tol, not tol
  int status = 0;           ///< Ipopt::ApplicationReturnStatus
  double nlp_error = 0.0;   ///< IPOPT's scaled KKT error at its answer
  int iterations = 0;
};

IpoptAnswer solve_with_ipopt(const VehicleModel& model, const Ocp& o) {
  Ipopt::SmartPtr<OcpNlp> nlp = new OcpNlp(model, o);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& opt = *app->Options();
  opt.SetIntegerValue("print_level", 0);
  opt.SetStringValue("sb", "yes");
  opt.SetStringValue("hessian_approximation", "limited-memory");
  opt.SetIntegerValue("limited_memory_max_history", 50);  // more than the 20-odd unknowns
  opt.SetIntegerValue("max_iter", 3000);
  // IPOPT aims at 1e-12 and, where the differences' noise (about 1e-11 of the gradient) stops it
  // short of that, settles for 1e-9 held over 15 iterations (Solved_To_Acceptable_Level; its
  // KKT error is reported). With the acceptable level at 1e-10 it wandered for hundreds of
  // iterations, and on the soft-limit case ended in its restoration phase
  // (Infeasible_Problem_Detected).
  opt.SetNumericValue("tol", 1e-12);
  opt.SetNumericValue("constr_viol_tol", 1e-12);
  opt.SetNumericValue("compl_inf_tol", 1e-12);
  opt.SetNumericValue("dual_inf_tol", 1e-10);
  opt.SetNumericValue("acceptable_tol", 1e-9);
  opt.SetNumericValue("acceptable_constr_viol_tol", 1e-9);
  opt.SetNumericValue("acceptable_compl_inf_tol", 1e-9);
  opt.SetNumericValue("acceptable_dual_inf_tol", 1e-9);
  // IPOPT relaxes every bound by 1e-8 of its size by default: 3.5e-5 N on a thrust limit, which
  // alone moved its answer by 4e-8 of dv_max from the SQP's (which keeps the bounds exactly).
  opt.SetNumericValue("bound_relax_factor", 0.0);
  IpoptAnswer a;
  if (app->Initialize() != Ipopt::Solve_Succeeded) return a;
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(nlp));
  a.status = st;
  a.solved = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
  a.acceptable = st == Ipopt::Solved_To_Acceptable_Level;
  a.nlp_error = nlp->nlp_error();
  a.moves = nlp->moves();
  a.iterations = Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : -1;
  return a;
}

/// Measured agreement of the SQP's plan and IPOPT at one sample.
struct Agreement {
  double moves = 0.0;      ///< max_i |dU_ipopt - dU_sqp|_i / dv_max_i
  double cost = 0.0;       ///< |J(dU_ipopt) - J(dU_sqp)| / J(dU_sqp), each slack its violation
  double outputs = 0.0;    ///< max |Y_own(dU_sqp) - plan outputs| (m, rad): the map is the library's
  double J_sqp = 0.0;
  double slack_sqp = 0.0;  ///< the SQP plan's largest soft-bound violation (m)
  double turn = 0.0;       ///< the plan's heading change over the horizon (rad)
  int rate_active = 0, thrust_active = 0;  ///< the SQP plan's moves at +-dv_max, inputs at a limit
  int sqp_qps = 0, ipopt_iterations = 0;
  bool ipopt_solved = false, ipopt_acceptable = false;
  double ipopt_error = 0.0;
  int ipopt_status = 0;
};

/// J(dU) with each slack the largest violation of its bound along Y(dU) (the least it can be).
double cost_of_moves(const VehicleModel& model, const Ocp& o, const VectorXd& dU, VectorXd* Y_out = nullptr) {
  const VectorXd Y = roll_out(model, o, dU);
  VectorXd eps(o.slacks());
  for (int b = 0; b < o.slacks(); ++b) eps[b] = violation(o, Y, b);
  if (Y_out != nullptr) *Y_out = Y;
  return cost(o, Y, dU, eps);
}

Agreement cross_check(const MpcController& mpc, const VehicleModel& model) {
  const Ocp o = ocp_of(mpc, model);
  const MpcPlan plan = mpc.plan();
  Agreement g;
  g.sqp_qps = mpc.core().last_iterations();
  const VectorXd& dU = plan.moves;
  VectorXd Y;
  g.J_sqp = cost_of_moves(model, o, dU, &Y);
  for (int t = 0; t < o.np; ++t) {
    for (int i = 0; i < kDof; ++i) g.outputs = std::max(g.outputs, std::abs(Y[kDof * t + i] - plan.outputs(t, i)));
  }
  for (int b = 0; b < o.slacks(); ++b) g.slack_sqp = std::max(g.slack_sqp, violation(o, Y, b));
  g.turn = std::abs(Y[kDof * (o.np - 1) + 3] - o.z0[kPsi]);
  VectorXd v = o.v_prev;
  for (int j = 0; j < o.nc; ++j) {
    v += dU.segment(o.nu * j, o.nu);
    for (int a = 0; a < o.nu; ++a) {
      g.rate_active += std::abs(std::abs(dU[o.nu * j + a]) - o.dv_max[a]) <= 1e-9 * o.dv_max[a];
      g.thrust_active += std::min(o.v_max[a] - v[a], v[a] - o.v_min[a]) <= 1e-9 * o.dv_max[a];
    }
  }
  const IpoptAnswer a = solve_with_ipopt(model, o);
  g.ipopt_solved = a.solved;
  g.ipopt_acceptable = a.acceptable;
  g.ipopt_error = a.nlp_error;
  g.ipopt_status = a.status;
  g.ipopt_iterations = a.iterations;
  if (!a.solved || a.moves.size() != dU.size()) return g;
  g.moves = 0.0;
  for (int i = 0; i < o.moves(); ++i) g.moves = std::max(g.moves, std::abs(a.moves[i] - dU[i]) / o.dv_max[i % o.nu]);
  g.cost = std::abs(cost_of_moves(model, o, a.moves) - g.J_sqp) / g.J_sqp;
  return g;
}

void report(const char* situation, const Agreement& g) {
  std::printf("[ measured ] SQP against IPOPT, %s: moves %.3g of dv_max, cost %.3g relative (J = %.10g); "
              "own roll-out against the plan %.3g; %d QPs; IPOPT %d iterations, KKT error %.2g%s; "
              "%d moves at the rate limit, %d inputs at a thrust limit, slack %.4g m, turn %.1f deg\n",
              situation, g.moves, g.cost, g.J_sqp, g.outputs, g.sqp_qps, g.ipopt_iterations, g.ipopt_error,
              g.ipopt_acceptable ? " (acceptable level)" : "", g.rate_active, g.thrust_active, g.slack_sqp,
              g.turn / kDeg);
}

void expect_agreement(const Agreement& g, int max_iterations) {
  ASSERT_TRUE(g.ipopt_solved) << "IPOPT status " << g.ipopt_status;
  EXPECT_GT(g.sqp_qps, 1) << "the SQP iterated (no lexicographic stage stood in for it)";
  EXPECT_LT(g.sqp_qps, max_iterations) << "the SQP converged within its iterations";
  // The roll-out above is the library's discrete map: at convergence the plan's outputs are it.
  EXPECT_LE(g.outputs, 1e-9);
  EXPECT_LE(g.moves, 1e-6);
  EXPECT_LE(g.cost, 1e-6);
}

/// Runs the closed loop (4-DOF Jiao-long in open water, no noise, as tests/study/mpc_rti_test.cpp)
/// from x0 (thrust 0) to sample `at`, the reference r(t), and cross-checks that sample's plan.
template <class Reference>
Agreement closed_loop_cross_check(const MpcSettings& s, const Vec8& x0, Reference r, int at,
                                  StepInfo* info = nullptr) {
  static const VehicleModel model(test::jiaolong());
  MpcController mpc(model, kTs, s);
  mpc.reset(x0, Vec4::Zero());
  Plant plant(model, test::open_water(), x0);
  for (int k = 0;; ++k) {
    const double t = k * kTs;
    Measurement m = plant.measure();
    m.t = t;
    const StepResult res = mpc.step(m, r(t));
    EXPECT_TRUE(usable(res.info.status)) << "t " << t;
    if (k == at) {
      EXPECT_TRUE(mpc.plan().valid);
      EXPECT_TRUE(mpc.core().input_matrix().isIdentity(0.0));
      EXPECT_EQ(mpc.settings().output, MpcOutput::kEstimate) << "no output offset in the SQP's cost";
      if (info != nullptr) *info = res.info;
      return cross_check(mpc, model);
    }
    plant.advance(res.command, kTs);
  }
}

TEST(SqpIpopt, TurnWhileMovingAgrees) {
  // 1 m/s north for 20 s, then a 90 deg turn to the east at the same speed (the reference moves
  // with the vehicle's path, as in tests/study/mpc_rti_test.cpp); 1.5 s into the turn.
  Vec8 x0 = Vec8::Zero();
  x0[kU] = 1.0;
  const auto r = [](double t) {
    constexpr double t_turn = 20.0;
    return Vec4(std::min(t, t_turn) + 5.0, std::max(0.0, t - t_turn), 0.0, t < t_turn ? 0.0 : 90.0 * kDeg);
  };
  const MpcSettings s = sqp_settings();
  const Agreement g = closed_loop_cross_check(s, x0, r, 43);
  report("90 deg turn at 1 m/s", g);
  EXPECT_GT(g.turn, 45.0 * kDeg) << "the plan turns";
  expect_agreement(g, s.rti.max_iterations);
}

TEST(SqpIpopt, ConstrainedHoverTransientAgrees) {
  // The hover step to (2 m, 1 m, 1 m, 10 deg) from rest, at its fourth sample: the plan pushes at
  // the rate limits and reaches thrust limits.
  const auto r = [](double) { return Vec4(2.0, 1.0, 1.0, 10.0 * kDeg); };
  const MpcSettings s = sqp_settings();
  StepInfo info;
  const Agreement g = closed_loop_cross_check(s, Vec8::Zero(), r, 3, &info);
  report("hover step, fourth sample", g);
  EXPECT_GT(info.active_constraints, 0);
  EXPECT_GT(g.rate_active, 0);
  EXPECT_GT(g.thrust_active, 0);
  expect_agreement(g, s.rti.max_iterations);
}

TEST(SqpIpopt, ActiveSoftDepthLimitAgrees) {
  // A dive from rest to 5 m under a soft depth limit at 3 m, 15 s in, as the plan reaches the
  // limit. With the penalty at 100 per m (1e5 by default) the optimum goes beyond the limit by
  // what the depth error is worth against the slack's cost, so the slack is > 0 and two soft
  // rows are active at the plan's deepest point.
  const auto r = [](double) { return Vec4(0.0, 0.0, 5.0, 0.0); };
  MpcSettings s = sqp_settings();
  s.output_limits.zeta_max = 3.0;
  s.output_limits.penalty = 100.0;
  const Agreement g = closed_loop_cross_check(s, Vec8::Zero(), r, 30);
  report("soft depth limit", g);
  EXPECT_GT(g.slack_sqp, 1e-3);
  expect_agreement(g, s.rti.max_iterations);
}

}  // namespace
}  // namespace uuvmpc
