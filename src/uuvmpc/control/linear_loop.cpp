// The linear closed loop of control/linear_loop.hpp (L1-L6).
#include "uuvmpc/control/linear_loop.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "uuvmpc/control/lqr.hpp"
#include "uuvmpc/control/mpc.hpp"

namespace uuvmpc {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

/// Readings per controller sample of a sensor (L1), and how many of them describe a sample
/// instant and arrive at it (the rest go to the sample before: between samples, or late).
struct ReadingRates {
  double now = 0.0, late = 0.0;
};
ReadingRates readings_per_sample(const SensorTiming& t, double Ts) noexcept {
  ReadingRates r;
  if (t.rate <= 0.0) {
    (t.latency > 0.0 ? r.late : r.now) = 1.0 / static_cast<double>(std::max(1, t.every));
    return r;
  }
  const double n = t.rate * Ts;
  if (t.latency > 0.0) {
    r.late = n;
    return r;
  }
  // The share of the reading times n / rate that fall on the sample grid k Ts.
  constexpr int kCount = 1000;
  int on_grid = 0;
  for (int i = 0; i < kCount; ++i) {
    const double samples = i / (t.rate * Ts);
    on_grid += std::abs(samples - std::round(samples)) < 1e-9 * std::max(1.0, samples);
  }
  r.now = n * on_grid / kCount;
  r.late = n - r.now;
  return r;
}

/// The estimator's maps (L2): z^_b = Ba a + Bz z_prev + Bv v, z^+ = Pe a + Pz z + Pzp z_prev + Pu u_prev + Pv v,
/// with a = z^+(k-1), z the plant at k and z_prev at k-1 (12 states), u_prev the command over
/// [k-1, k) and v the noise [now; late].
struct EstimateMaps {
  MatrixXd Ba, Bzp, Bv;                // z^_b
  MatrixXd Pa, Pz, Pzp, Pu, Pv;        // z^+
};
EstimateMaps estimate_maps(const SteadyFilter& f, const EquivalentSensors& s) {
  const auto mn = s.now.var.size(), ml = s.late.var.size();
  const MatrixXd I = MatrixXd::Identity(16, 16);
  EstimateMaps m;
  // z^_b = (I - Kl Hl) a + Kl Hl z_prev + Kl v_late
  m.Ba = I - f.K_late * s.late.H;
  m.Bzp = f.K_late * s.late.H.leftCols(12);
  m.Bv = MatrixXd::Zero(16, mn + ml);
  m.Bv.rightCols(ml) = f.K_late;
  // z^- = A z^_b + B u_prev; z^+ = (I - Kn Hn) z^- + Kn Hn z + Kn v_now
  const MatrixXd Mn = I - f.K_now * s.now.H;
  m.Pa = Mn * f.A * m.Ba;
  m.Pzp = Mn * f.A * m.Bzp;
  m.Pu = Mn * f.B;
  m.Pz = f.K_now * s.now.H.leftCols(12);
  m.Pv = Mn * f.A * m.Bv;
  m.Pv.leftCols(mn) += f.K_now;
  return m;
}

void add_component(EquivalentSensors::Group& g, int state, double var, std::string name) {
  const auto m = g.var.size();
  g.H.conservativeResize(m + 1, 16);
  g.H.row(m).setZero();
  g.H(m, state) = 1.0;
  g.var.conservativeResize(m + 1);
  g.var[m] = var;
  g.names.push_back(std::move(name));
}

}  // namespace

std::vector<std::string> EquivalentSensors::names() const {
  std::vector<std::string> out = now.names;
  for (const std::string& n : late.names) out.push_back(n + " (late)");
  return out;
}

EquivalentSensors equivalent_sensors(const EstimatorSettings& settings, double Ts) {
  EquivalentSensors out;
  out.now.H.resize(0, 16);
  out.late.H.resize(0, 16);
  for (int k = 0; k < kSensorKinds; ++k) {
    const auto kind = static_cast<SensorKind>(k);
    if (!settings.sensors.declared(kind)) continue;
    const ReadingRates n = readings_per_sample(settings.sensors.timing(kind), Ts);
    for (int i = 0; i < sensor_components(kind); ++i) {
      const double sd = settings.assumed_noise(kind, i);
      const int st = measured_state(kind, i);
      const std::string name = sensor_components(kind) == 1
                                   ? std::string(kSensorNames[static_cast<std::size_t>(k)])
                                   : std::string(kSensorNames[static_cast<std::size_t>(k)]) + "." + kStateNames[st];
      if (n.now > 0.0) add_component(out.now, st, sd * sd / n.now, name);
      if (n.late > 0.0) add_component(out.late, st, sd * sd / n.late, name);
    }
  }
  return out;
}

SteadyFilter steady_filter(const Estimator& estimator, const ActuatedModel& model, double psi, const Vec4& thrust,
                           const EquivalentSensors& sensors) {
  SteadyFilter f;
  Vec16 c;
  Mat16 Q;
  estimator.transition(model, psi, thrust, f.A, f.B, c, Q);
  const auto update = [](const MatrixXd& P, const EquivalentSensors::Group& g, MatrixXd* K) {
    if (g.var.size() == 0) {
      if (K) *K = MatrixXd::Zero(16, 0);
      return P;
    }
    const MatrixXd S = g.H * P * g.H.transpose() + MatrixXd(g.var.asDiagonal());
    const MatrixXd gain = (S.ldlt().solve(g.H * P)).transpose();
    if (K) *K = gain;
    MatrixXd post = P - gain * g.H * P;
    return MatrixXd(0.5 * (post + post.transpose()));
  };
  // The recursion a -> (late) -> propagate -> (now) -> a, iterated from a large a.
  MatrixXd a = Q * 1e4;
  for (int iter = 0; iter < 20000; ++iter) {
    MatrixXd prior = f.A * update(a, sensors.late, nullptr) * f.A.transpose() + Q;
    prior = 0.5 * (prior + prior.transpose());
    const MatrixXd next = update(prior, sensors.now, nullptr);
    const double change = (next - a).cwiseAbs().maxCoeff();
    a = next;
    f.P = prior;
    if (change <= 1e-13 * a.cwiseAbs().maxCoeff()) {
      f.converged = true;
      break;
    }
  }
  (void)update(a, sensors.late, &f.K_late);
  (void)update(f.P, sensors.now, &f.K_now);
  return f;
}

ActuatedModel loop_plant(const VehicleModel& model, const Vec8& x0, double Ts) {
  return discretise_actuated(model, x0, Ts, model.vehicle().thrusters.time_constant > 0.0);
}

namespace {

/// The loop's state layout shared by both laws: [z (12); z_prev (12); a = z^+(k-1) (16); rest].
constexpr int kIz = 0, kIzp = 12, kIa = 24, kIrest = 40;

/// z^+(k) = Zs s + Pv v for a loop of n states whose previous command is Gprev s(iu ...).
MatrixXd posterior_rows(const EstimateMaps& em, Eigen::Index n, int iu, const MatrixXd& Gprev) {
  MatrixXd Zs = MatrixXd::Zero(16, n);
  Zs.middleCols(kIa, 16) = em.Pa;
  Zs.middleCols(kIz, 12) = em.Pz;
  Zs.middleCols(kIzp, 12) = em.Pzp;
  Zs.middleCols(iu, Gprev.cols()) = em.Pu * Gprev;
  return Zs;
}

/// The rows common to both loops for a command u = Lu s + Du v: the plant, its previous state
/// and the estimator's posterior a(k+1) = z^+(k) = Zs s + Pv v; and the outputs (delivered thrust,
/// true outputs, margin input).
void common_rows(LinearLoop& L, const ActuatedModel& plant, const EstimateMaps& em, const MatrixXd& Zs,
                 const MatrixXd& Lu, const MatrixXd& Du) {
  L.A.block(kIz, kIz, 12, 12) = plant.Ad;
  L.A.middleRows(kIz, 12) += plant.Bd * Lu;
  L.G.middleRows(kIz, 12) = plant.Bd * Du;
  L.A.block(kIzp, kIz, 12, 12).setIdentity();
  L.A.middleRows(kIa, 16) = Zs;
  L.G.middleRows(kIa, 16) = em.Pv;
  const auto n = L.A.rows();
  L.Y = MatrixXd::Zero(4, n);
  for (int i = 0; i < 4; ++i) L.Y(i, kIz + kXi + i) = 1.0;
  L.Bw = MatrixXd::Zero(n, 4);
  L.Bw.middleRows(kIz, 12) = plant.Bd;
  if (plant.lag) {
    L.T = MatrixXd::Zero(4, n);
    for (int i = 0; i < 4; ++i) L.T(i, kIz + kThrustStates + i) = 1.0;
  } else {
    L.T = L.U;
  }
}

}  // namespace

LinearLoop mpc_loop(const IncrementalMpc& mpc, const ActuatedModel& prediction, const ActuatedModel& plant,
                    const Vec8& x, const Vec4& Q) {
  const MpcSettings& s = mpc.settings();
  const int nz = mpc.model_states(), nu = mpc.inputs(), np = s.Np, nc = s.Nc, na = nz + 4, nv = nu * nc;
  const Estimator& est = mpc.estimator();
  // L3: the unconstrained first move, dv = Kr Rs - Kx x_a.
  const MpcPrediction p = mpc.prediction_at(prediction);
  const MatrixXd& F = p.F();
  const MatrixXd Phi = p.Phi().leftCols(nv);
  const VectorXd qbar = Q.replicate(np, 1);
  MatrixXd Rbar = MatrixXd::Zero(nv, nv);
  for (int j = 0; j < nc; ++j) Rbar.block(nu * j, nu * j, nu, nu) = mpc.qp().input_weight();
  const MatrixXd PtQ = Phi.transpose() * qbar.asDiagonal();
  const MatrixXd Hs = PtQ * Phi + Rbar;
  // With a reference trajectory (MpcSettings::reference_time) Rs holds a^i y(k) + (1 - a^i) r: the
  // law feeds back y(k) through Rs too, dv = K (Rs - F x_a) = -K (F - S) x_a, S's block row i
  // diag(a^(i+1)) on the outputs of x_a (the deviation of r is zero).
  MatrixXd Fs = F;
  const double Ts = est.sample_time();
  for (int k = 0; k < 4; ++k) {
    const double T = s.reference_time ? (*s.reference_time)[k] : 0.0;
    if (!(T > 0.0)) continue;
    const double a = std::exp(-Ts / T);
    double ai = 1.0;
    for (int i = 0; i < np; ++i) {
      ai *= a;
      Fs(4 * i + k, nz + k) -= ai;
    }
  }
  const MatrixXd Kx = Hs.ldlt().solve(PtQ * Fs).topRows(nu);
  // L2 at the MPC's own model.
  const EquivalentSensors sens = equivalent_sensors(est.settings(), est.sample_time());
  const MatrixXd& Gin = mpc.input_matrix();  // 4 x nu
  const Vec4 u0 = Gin * mpc.input();
  const SteadyFilter filt = steady_filter(est, prediction, x(kPsi), u0, sens);
  const EstimateMaps em = estimate_maps(filt, sens);
  const auto mn = sens.now.var.size(), m = mn + sens.late.var.size();
  // s = [z; z_prev; a; u_prev]: the law is u = u_prev + Gin dv, so the previous decision variables
  // enter only through the wrench they made (a redundant thruster set's null space drops out).
  const int iv = kIrest, n = kIrest + 4;
  // z^+ and z^_b as maps of s and v.
  const MatrixXd Zs = posterior_rows(em, n, iv, MatrixXd::Identity(4, 4));
  MatrixXd Bs = MatrixXd::Zero(16, n);
  Bs.middleCols(kIa, 16) = em.Ba;
  Bs.middleCols(kIzp, 12) = em.Bzp;
  // x_a = X s + Xv v.
  MatrixXd X = MatrixXd::Zero(na, n), Xv = MatrixXd::Zero(na, m);
  X.topRows(nz) = (Zs - Bs).topRows(nz);
  Xv.topRows(nz) = (em.Pv - em.Bv).topRows(nz);
  if (s.output == MpcOutput::kEstimate) {
    X.bottomRows(4) = Zs.middleRows(kXi, 4);
    Xv.bottomRows(4) = em.Pv.middleRows(kXi, 4);
  } else {
    // The measured outputs themselves: the true ones plus their sensors' (now) noise.
    for (int i = 0; i < 4; ++i) X(nz + i, kIz + kXi + i) = 1.0;
    for (Eigen::Index r = 0; r < mn; ++r) {
      for (int i = 0; i < 4; ++i) {
        if (sens.now.H(r, kXi + i) != 0.0) Xv(nz + i, r) = 1.0;
      }
    }
  }
  MatrixXd Lu = -Gin * Kx * X;  // u = Lu s + Du noise
  Lu.middleCols(iv, 4) += MatrixXd::Identity(4, 4);
  const MatrixXd Du = -Gin * Kx * Xv;
  LinearLoop L;
  L.A = MatrixXd::Zero(n, n);
  L.G = MatrixXd::Zero(n, m);
  L.U = Lu;
  L.Du = Du;
  common_rows(L, plant, em, Zs, L.U, L.Du);
  L.A.middleRows(iv, 4) = Lu;
  L.G.middleRows(iv, 4) = Du;
  L.noise_var.resize(m);
  L.noise_var << sens.now.var, sens.late.var;
  L.noise_names = sens.names();
  const Eigen::SelfAdjointEigenSolver<MatrixXd> hs(Hs, Eigen::EigenvaluesOnly);
  L.hessian_condition = hs.eigenvalues().maxCoeff() / hs.eigenvalues().minCoeff();
  return L;
}

LinearLoop lqr_loop(const LqrController& lqr, const Vec8& x0) {
  const double Ts = lqr.sample_time();
  const Estimator& est = lqr.estimator();
  const ActuatedModel am = discretise_actuated(lqr.model(), x0, Ts, true);
  const Eigen::Matrix<double, 4, 12> K = lqr.gain_at(x0);
  const EquivalentSensors sens = equivalent_sensors(est.settings(), Ts);
  const Vec4 u0 = -lqr.model().restoring_forces();
  const SteadyFilter filt = steady_filter(est, am, x0(kPsi), u0, sens);
  const EstimateMaps em = estimate_maps(filt, sens);
  const ActuatedModel plant = loop_plant(lqr.model(), x0, Ts);
  const auto m = sens.now.var.size() + sens.late.var.size();
  // s = [z; z_prev; a; q; u_prev]; x^ = S8 z^+; u = -Kx x^ - Kq q; q+ = q + Ts C x^.
  const int iq = kIrest, iu = kIrest + 4, n = kIrest + 8;
  const MatrixXd Zs = posterior_rows(em, n, iu, MatrixXd::Identity(4, 4));
  const MatrixXd Kx = K.leftCols<8>(), Kq = K.rightCols<4>();
  MatrixXd Lu = -Kx * Zs.topRows(8);
  Lu.middleCols(iq, 4) -= Kq;
  const MatrixXd Du = -Kx * em.Pv.topRows(8);
  LinearLoop L;
  L.A = MatrixXd::Zero(n, n);
  L.G = MatrixXd::Zero(n, m);
  L.U = Lu;
  L.Du = Du;
  common_rows(L, plant, em, Zs, Lu, Du);
  L.A.block(iq, 0, 4, n) = Ts * Zs.middleRows(kXi, 4);
  L.A.block(iq, iq, 4, 4) += Mat4::Identity();
  L.G.middleRows(iq, 4) = Ts * em.Pv.middleRows(kXi, 4);
  L.A.middleRows(iu, 4) = Lu;
  L.G.middleRows(iu, 4) = Du;
  L.noise_var.resize(m);
  L.noise_var << sens.now.var, sens.late.var;
  L.noise_names = sens.names();
  return L;
}

LoopAnalysis analyse_loop(const LinearLoop& loop, double Ts, bool margins) {
  LoopAnalysis out;
  const auto n = loop.A.rows();
  const Eigen::EigenSolver<MatrixXd> eig(loop.A, false);
  for (Eigen::Index i = 0; i < n; ++i) {
    out.poles.push_back(eig.eigenvalues()[i]);
    out.max_pole_magnitude = std::max(out.max_pole_magnitude, std::abs(eig.eigenvalues()[i]));
  }
  out.stable = out.max_pole_magnitude < 1.0 - 1e-12;
  if (!out.stable) {
    out.thrust_std.setConstant(std::numeric_limits<double>::infinity());
    out.command_std.setConstant(std::numeric_limits<double>::infinity());
    out.output_std.setConstant(std::numeric_limits<double>::infinity());
    return out;
  }
  // L5 by Smith's doubling: S = sum_j A^j W A^jT, in 2^k terms after k rounds.
  const MatrixXd W = loop.G * loop.noise_var.asDiagonal() * loop.G.transpose();
  MatrixXd S = W, Ak = loop.A;
  for (int k = 0; k < 64; ++k) {
    const MatrixXd term = Ak * S * Ak.transpose();
    S += term;
    Ak = Ak * Ak;
    if (term.cwiseAbs().maxCoeff() <= 1e-15 * S.cwiseAbs().maxCoeff()) break;
  }
  const MatrixXd var_u =
      loop.U * S * loop.U.transpose() + loop.Du * loop.noise_var.asDiagonal() * loop.Du.transpose();
  // The delivered thrust is a state (the plant's lag) when the vehicle has one, else the command.
  const bool lagged = loop.T.rows() == 4 && !(loop.T.array() == loop.U.array()).all();
  const MatrixXd var_t = lagged ? MatrixXd(loop.T * S * loop.T.transpose()) : var_u;
  const MatrixXd var_y = loop.Y * S * loop.Y.transpose();
  for (int i = 0; i < 4; ++i) {
    out.command_std[i] = std::sqrt(std::max(0.0, var_u(i, i)));
    out.thrust_std[i] = std::sqrt(std::max(0.0, var_t(i, i)));
    out.output_std[i] = std::sqrt(std::max(0.0, var_y(i, i)));
  }
  if (!margins) return out;
  // L6 on a logarithmic grid of theta = omega Ts in [1e-4, pi].
  constexpr int kPoints = 400;
  const MatrixXd I = MatrixXd::Identity(n, n);
  std::vector<std::array<std::complex<double>, 4>> Ls(kPoints);
  std::vector<double> theta(kPoints);
  for (int p = 0; p < kPoints; ++p) {
    theta[static_cast<std::size_t>(p)] = 1e-4 * std::pow(std::numbers::pi / 1e-4, p / double(kPoints - 1));
    const std::complex<double> zc = std::polar(1.0, theta[static_cast<std::size_t>(p)]);
    const Eigen::MatrixXcd M = zc * I.cast<std::complex<double>>() - loop.A.cast<std::complex<double>>();
    const Eigen::PartialPivLU<Eigen::MatrixXcd> lu(M);
    const Eigen::MatrixXcd X = lu.solve(loop.Bw.cast<std::complex<double>>());
    const Eigen::MatrixXcd T = loop.U.cast<std::complex<double>>() * X;
    for (int i = 0; i < 4; ++i) {
      const std::complex<double> t = T(i, i);
      Ls[static_cast<std::size_t>(p)][static_cast<std::size_t>(i)] = -t / (1.0 + t);
    }
  }
  for (int i = 0; i < 4; ++i) {
    LoopMargins& mg = out.margins[static_cast<std::size_t>(i)];
    double phase_prev = 0.0, mag_prev = 0.0;
    for (int p = 0; p < kPoints; ++p) {
      const std::complex<double> L = Ls[static_cast<std::size_t>(p)][static_cast<std::size_t>(i)];
      const double mag = std::abs(L);
      double phase = std::arg(L);  // unwrapped along the grid
      if (p > 0) {
        while (phase - phase_prev > std::numbers::pi) phase -= 2.0 * std::numbers::pi;
        while (phase - phase_prev < -std::numbers::pi) phase += 2.0 * std::numbers::pi;
        const double th0 = theta[static_cast<std::size_t>(p - 1)], th1 = theta[static_cast<std::size_t>(p)];
        if ((mag_prev - 1.0) * (mag - 1.0) <= 0.0 && mag_prev != mag) {
          const double a = (1.0 - mag_prev) / (mag - mag_prev);
          const double th = th0 + a * (th1 - th0);
          const double ph = phase_prev + a * (phase - phase_prev);
          double pm = std::remainder(ph + std::numbers::pi, 2.0 * std::numbers::pi);  // 180 deg + angle L
          const double pm_deg = pm * 180.0 / std::numbers::pi;
          if (pm_deg < mg.phase_margin_deg) {
            mg.phase_margin_deg = pm_deg;
            mg.crossover_rad_s = th / Ts;
            mg.delay_margin_s = pm > 0.0 ? pm / (th / Ts) : 0.0;
          }
        }
        // Phase crossings of -180 deg (mod 360).
        const double k0 = std::floor((phase_prev + std::numbers::pi) / (2.0 * std::numbers::pi));
        const double k1 = std::floor((phase + std::numbers::pi) / (2.0 * std::numbers::pi));
        if (k0 != k1) {
          const double target = 2.0 * std::numbers::pi * std::max(k0, k1) - std::numbers::pi;
          const double a = (target - phase_prev) / (phase - phase_prev);
          const double mg_abs = mag_prev + a * (mag - mag_prev);
          if (mg_abs > 0.0 && mg_abs < 1.0) mg.gain_margin_db = std::min(mg.gain_margin_db, -20.0 * std::log10(mg_abs));
        }
      }
      phase_prev = phase;
      mag_prev = mag;
    }
    // At the Nyquist frequency L is real: a negative value is a phase crossing there.
    const std::complex<double> L_pi = Ls.back()[static_cast<std::size_t>(i)];
    if (L_pi.real() < 0.0 && std::abs(L_pi.imag()) <= 1e-9 * std::abs(L_pi) && std::abs(L_pi) < 1.0) {
      mg.gain_margin_db = std::min(mg.gain_margin_db, -20.0 * std::log10(std::abs(L_pi)));
    }
  }
  return out;
}

}  // namespace uuvmpc
