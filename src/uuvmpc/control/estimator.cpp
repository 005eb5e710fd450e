// The multi-rate Kalman filter of control/estimator.hpp (equations E1-E9 of docs/estimation.md).
#include "uuvmpc/control/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "uuvmpc/control/riccati.hpp"
#include "uuvmpc/model/kinematics.hpp"

namespace uuvmpc {

namespace {

/// Times closer than this are the same instant.
constexpr double kTimeTolerance = 1e-9;
/// Added to the process noise's diagonal, so that P stays positive definite whatever the model.
constexpr double kProcessFloor = 1e-14;

/// The upper tail of the chi-square distribution with 3 degrees of freedom:
/// Q3(x) = erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2).
double chi2_3_tail(double x) noexcept {
  return std::erfc(std::sqrt(0.5 * x)) + std::sqrt(2.0 * x / std::numbers::pi) * std::exp(-0.5 * x);
}

/// E8: the chi-square quantiles of 1, 2 and 3 degrees of freedom with the tail probability of
/// +-g on one normal axis, q = erfc(g / sqrt 2): g^2, -2 ln q, and Q3^-1(q) by bisection.
std::array<double, 3> gate_thresholds(double g) noexcept {
  const double q = std::erfc(g / std::sqrt(2.0));
  std::array<double, 3> out{g * g, -2.0 * std::log(q), 0.0};
  double lo = 0.0, hi = std::max(4.0 * g * g + 20.0, 50.0);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (chi2_3_tail(mid) > q) lo = mid;
    else hi = mid;
  }
  out[2] = 0.5 * (lo + hi);
  return out;
}

}  // namespace

void EstimatorSettings::validate() const {
  validate_fields(*this);
  sensors.validate();
}

double EstimatorSettings::assumed_noise(SensorKind k, int i) const noexcept {
  double sd = sensors.noise(k, i);
  switch (k) {
    case SensorKind::kPosition: sd = position_std > 0.0 ? position_std : sd; break;
    case SensorKind::kDepth: sd = depth_std > 0.0 ? depth_std : sd; break;
    case SensorKind::kHeading: sd = heading_std > 0.0 ? heading_std : sd; break;
    case SensorKind::kDvl: sd = dvl_std[std::clamp(i, 0, 2)] > 0.0 ? dvl_std[std::clamp(i, 0, 2)] : sd; break;
    case SensorKind::kGyro: sd = gyro_std > 0.0 ? gyro_std : sd; break;
  }
  return std::max(sd, kNoiseFloor[static_cast<std::size_t>(k)]);
}

Estimator::Estimator(const EstimatorSettings& settings, const ThrusterLimits& limits, double Ts)
    : settings_(settings), Ts_(Ts) {
  try {
    settings_.validate();
  } catch (const SettingError& e) {
    throw e.prefixed("estimator");
  }
  SettingsValidator().number("sample_time", Ts, kSampleTimeRange, "s");
  for (int i = 0; i < 4; ++i) limit_[i] = std::max(limits.max[i], -limits.min[i]);
  gate_ = gate_thresholds(settings_.gate_sigma);
  // E7: the present sample, the one before (the MPC's increment), and every sample a reading may
  // still describe when it arrives: its latency plus up to one sample of its own timing.
  const double latency = settings_.sensors.max_latency();
  const auto n = static_cast<std::size_t>(std::ceil(latency / Ts - kTimeTolerance)) + 3;
  state_.slots.resize(n);
}

void Estimator::transition(const ActuatedModel& model, double psi, const Vec4& thrust, Mat16& A, Mat16x4& B,
                           Vec16& c, Mat16& Q) const noexcept {
  // E1.
  A.setIdentity();
  A.topLeftCorner<12, 12>() = model.Ad;
  B.setZero();
  B.topRows<12>() = model.Bd;
  c.setZero();
  c.head<12>() = model.dd;
  const bool with_d = settings_.disturbance_fraction > 0.0;
  if (with_d) {
    // Rd(psi): the earth-frame horizontal force [d_xi d_eta] in body axes, R(psi)^T (eq. 3).
    const double cs = std::cos(psi), sn = std::sin(psi);
    A.block<12, 1>(0, kDisturbanceStates) = cs * model.Bf.col(kSurge) - sn * model.Bf.col(kSway);
    A.block<12, 1>(0, kDisturbanceStates + 1) = sn * model.Bf.col(kSurge) + cs * model.Bf.col(kSway);
    A.block<12, 2>(0, kDisturbanceStates + 2) = model.Bf.rightCols<2>();
  }
  // E3.
  Q.setZero();
  Vec4 force_var;
  for (int i = 0; i < 4; ++i) {
    const double sd_1s = settings_.force_std[i] > 0.0 ? settings_.force_std[i] : settings_.force_fraction * limit_[i];
    const double relative = settings_.model_error * std::abs(thrust[i]);
    force_var[i] = (sd_1s * sd_1s + relative * relative) / Ts_;  // a white force averaged over Ts (1 s average given)
  }
  const Eigen::Matrix<double, 12, 4> BfS = model.Bf * force_var.asDiagonal();
  Q.topLeftCorner<12, 12>().noalias() = BfS.lazyProduct(model.Bf.transpose());
  if (model.lag) {
    for (int i = 0; i < 4; ++i) {
      const double sd = settings_.thrust_fraction * limit_[i];
      Q(kThrustStates + i, kThrustStates + i) += sd * sd * Ts_;
    }
  }
  if (with_d) {
    const double horizontal = std::max(limit_[kSurge], limit_[kSway]);
    const Vec4 scale(horizontal, horizontal, limit_[kHeave], limit_[kYaw]);
    for (int i = 0; i < 4; ++i) {
      const double sd = settings_.disturbance_fraction * scale[i];
      Q(kDisturbanceStates + i, kDisturbanceStates + i) = sd * sd * Ts_ / settings_.disturbance_time;
    }
  }
  Q.diagonal().array() += kProcessFloor;
}

void Estimator::reset(const Vec8& x0, const Vec4& T0, const ActuatedModel& model) {
  if (!x0.allFinite() || !T0.allFinite()) throw std::invalid_argument("estimator: reset state is not finite");
  lag_ = model.lag;
  for (Slot& s : state_.slots) s = Slot{};
  state_.head = 0;
  state_.counts = {};
  state_.corrected = false;
  Slot& s = slot();
  s.prior.setZero();
  s.prior.head<8>() = x0;
  if (lag_) s.prior.segment<4>(kThrustStates) = T0;
  // The filter's steady covariance at this model with every sensor reporting at each sample.
  Mat16 A, Q;
  Mat16x4 B;
  Vec16 c;
  transition(model, x0[kPsi], T0, A, B, c, Q);
  Mat16 P = Q * 1e4;
  for (int iter = 0; iter < 5000; ++iter) {
    Mat16 Pp = P;
    for (int k = 0; k < kSensorKinds; ++k) {
      const auto kind = static_cast<SensorKind>(k);
      if (!settings_.sensors.declared(kind)) continue;
      for (int i = 0; i < sensor_components(kind); ++i) {
        const int st = measured_state(kind, i);
        const double sd = settings_.assumed_noise(kind, i);
        const double sv = Pp(st, st) + sd * sd;
        const Vec16 ph = Pp.col(st);
        Pp.noalias() -= ph * ph.transpose() / sv;
      }
    }
    Mat16 Pn = A * Pp * A.transpose() + Q;
    Pn = 0.5 * (Pn + Pn.transpose());
    const double change = (Pn - P).cwiseAbs().maxCoeff();
    P = Pn;
    if (change <= 1e-12 * P.cwiseAbs().maxCoeff()) break;
  }
  if (!P.allFinite()) throw std::runtime_error("estimator: the covariance of the reset model is not finite");
  if (settings_.disturbance_fraction > 0.0) {
    // E9: the slow force is unknown at the start.
    const double horizontal = std::max(limit_[kSurge], limit_[kSway]);
    const Vec4 scale(horizontal, horizontal, limit_[kHeave], limit_[kYaw]);
    for (int i = 0; i < 4; ++i) {
      const double sd = settings_.initial_disturbance_fraction * scale[i];
      P(kDisturbanceStates + i, kDisturbanceStates + i) += sd * sd;
    }
  }
  s.prior_P = P;
  s.post = s.prior;
  s.post_P = s.prior_P;
}

const Vec16& Estimator::previous_estimate() const noexcept {
  if (state_.head == 0) return estimate();
  return state_.slots[index(state_.head - 1)].post;
}

void Estimator::propagate(const Slot& s, Vec16& z, Mat16& P) noexcept {
  // E1/E3: z = A z + B u + c, P = A P A^T + Q. A's exact zeros (the vehicle's block pattern, the
  // disturbance and lag blocks: about half of it) are skipped; A P A^T = (P A^T)^T A^T since P is
  // symmetric, and the result is symmetrised.
  z.noalias() = s.A.lazyProduct(s.post) + s.B.lazyProduct(s.u);
  z += s.c;
  const Mat16 At = s.A.transpose();
  const Mat16 PAt = times_skipping_zeros<16>(s.post_P, At);
  Mat16 APAt = times_skipping_zeros<16>(Mat16(PAt.transpose()), At);
  APAt += s.Q;
  P = 0.5 * (APAt + APAt.transpose());
}

void Estimator::update_scalar(Vec16& z, Mat16& P, const Eigen::Matrix<double, 1, 16>& h, double innovation,
                              double variance) const noexcept {
  // E6: one scalar Kalman update, P - (P h^T)(P h^T)^T / s keeps P exactly symmetric.
  const Vec16 ph = P.lazyProduct(h.transpose());
  const double s = h.dot(ph) + variance;
  if (!(s > 0.0)) return;
  z.noalias() += ph * (innovation / s);
  P.noalias() -= ph * (ph.transpose() / s);
}

bool Estimator::fuse(Slot& s) noexcept {
  s.post = s.prior;
  s.post_P = s.prior_P;
  for (int j = 0; j < s.records; ++j) {
    Record& r = s.record[static_cast<std::size_t>(j)];
    if (r.decision < 0) continue;
    const int n = sensor_components(r.sensor);
    // E5: the rows of H and the predicted reading, on the state interpolated within the sample.
    Eigen::Matrix<double, 3, 16> H = Eigen::Matrix<double, 3, 16>::Zero();
    Vec3 predicted = Vec3::Zero(), var = Vec3::Zero();
    std::array<bool, 3> use{false, false, false};
    int used = 0;
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(r.value[i])) continue;
      const int st = measured_state(r.sensor, i);
      if (r.alpha > 0.0) {
        H.row(i) = r.alpha * s.A.row(st);
        H(i, st) += 1.0 - r.alpha;
        predicted[i] = H.row(i).dot(s.post) + r.alpha * (s.B.row(st).dot(s.u) + s.c[st]);
      } else {
        H(i, st) = 1.0;
        predicted[i] = s.post[st];
      }
      const double sd = settings_.assumed_noise(r.sensor, i);
      var[i] = sd * sd;
      use[static_cast<std::size_t>(i)] = true;
      ++used;
    }
    if (used == 0) continue;
    Vec3 e = Vec3::Zero();
    for (int i = 0; i < n; ++i) {
      if (!use[static_cast<std::size_t>(i)]) continue;
      e[i] = r.value[i] - predicted[i];
      if (r.sensor == SensorKind::kHeading) e[i] = wrap_angle(e[i]);
    }
    SensorCounts& count = state_.counts[static_cast<std::size_t>(r.sensor)];
    if (r.decision == 0) {
      // E8: the gate on the reading's components together.
      Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
      Vec3 eu = Vec3::Zero();
      int m = 0;
      std::array<int, 3> idx{};
      for (int i = 0; i < n; ++i) {
        if (use[static_cast<std::size_t>(i)]) idx[static_cast<std::size_t>(m++)] = i;
      }
      for (int a = 0; a < m; ++a) {
        eu[a] = e[idx[static_cast<std::size_t>(a)]];
        for (int b = 0; b < m; ++b) {
          const int ia = idx[static_cast<std::size_t>(a)], ib = idx[static_cast<std::size_t>(b)];
          S(a, b) = H.row(ia).dot(s.post_P.lazyProduct(H.row(ib).transpose())) + (ia == ib ? var[ia] : 0.0);
        }
      }
      double d2 = 0.0;
      if (m == 1) {
        d2 = eu[0] * eu[0] / S(0, 0);
      } else {
        const Eigen::LLT<Eigen::Matrix3d> llt(S);
        const Vec3 w = llt.matrixL().solve(eu);
        d2 = w.head(m).squaredNorm();
        if (llt.info() != Eigen::Success || !std::isfinite(d2)) d2 = std::numeric_limits<double>::infinity();
      }
      const bool pass = d2 <= gate(m);
      const bool reacquire = settings_.reacquire_after > 0 && count.rejected_in_a_row >= settings_.reacquire_after;
      if (pass || reacquire) {
        r.decision = 1;
        ++count.fused;
        count.rejected_in_a_row = 0;
      } else {
        r.decision = -1;
        ++count.rejected;
        ++count.rejected_in_a_row;
        continue;
      }
    }
    // E6: component by component (independent noise), each on the state the previous left.
    for (int i = 0; i < n; ++i) {
      if (!use[static_cast<std::size_t>(i)]) continue;
      const int st = measured_state(r.sensor, i);
      double innovation = 0.0;
      if (r.alpha > 0.0) {
        innovation = r.value[i] - (H.row(i).dot(s.post) + r.alpha * (s.B.row(st).dot(s.u) + s.c[st]));
      } else {
        innovation = r.value[i] - s.post[st];
      }
      if (r.sensor == SensorKind::kHeading) innovation = wrap_angle(innovation);
      update_scalar(s.post, s.post_P, H.row(i), innovation, var[i]);
    }
  }
  return s.post.allFinite() && s.post_P.allFinite();
}

EstimatorStatus Estimator::correct(const Measurement& m) noexcept {
  const long k = state_.head;
  Slot& now = slot();
  now.t = m.t;
  now.records = 0;
  // The samples the buffer holds: the present one and those before it since reset().
  const long held = std::min<long>(k + 1, static_cast<long>(state_.slots.size()));
  long earliest = k;
  auto add = [&](SensorKind kind, double time, const Vec3& value, bool valid) {
    SensorCounts& count = state_.counts[static_cast<std::size_t>(kind)];
    bool any = false;
    for (int i = 0; i < sensor_components(kind); ++i) any = any || std::isfinite(value[i]);
    if (!valid || !any || !std::isfinite(time)) {
      ++count.invalid;
      return;
    }
    // E7: the sample j <= k with t_j <= time < t_j+1, and where in it (alpha).
    long back = 0;
    double alpha = 0.0;
    if (time < m.t - kTimeTolerance) {
      back = static_cast<long>(std::ceil((m.t - time) / Ts_ - kTimeTolerance));
      if (back >= held) {
        ++count.too_old;
        return;
      }
      const Slot& at = state_.slots[index(k - back)];
      alpha = std::clamp((time - at.t) / Ts_, 0.0, 1.0 - 1e-12);
      if (alpha < kTimeTolerance) alpha = 0.0;
    }
    Slot& target = state_.slots[index(k - back)];
    if (target.records >= kMaxRecords) {
      ++count.too_old;
      return;
    }
    Record& r = target.record[static_cast<std::size_t>(target.records++)];
    r.sensor = kind;
    r.decision = 0;
    r.alpha = alpha;
    r.value = value;
    earliest = std::min(earliest, k - back);
  };
  if (m.has_readings) {
    for (int i = 0; i < m.reading_count; ++i) {
      const SensorReading& r = m.readings[static_cast<std::size_t>(i)];
      add(r.sensor, r.time, r.value, r.valid);
    }
  } else {
    // The legacy form: every valid output and measured velocity, now.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (m.valid[0] || m.valid[1]) {
      add(SensorKind::kPosition, m.t, Vec3(m.valid[0] ? m.y[0] : nan, m.valid[1] ? m.y[1] : nan, 0.0), true);
    }
    if (m.valid[2]) add(SensorKind::kDepth, m.t, Vec3(m.y[2], 0.0, 0.0), true);
    if (m.valid[3]) add(SensorKind::kHeading, m.t, Vec3(m.y[3], 0.0, 0.0), true);
    if ((m.measured_velocities & 0x07U) != 0) {
      add(SensorKind::kDvl, m.t,
          Vec3(m.velocity_measured(0) ? m.nu[0] : nan, m.velocity_measured(1) ? m.nu[1] : nan,
               m.velocity_measured(2) ? m.nu[2] : nan),
          true);
    }
    if (m.velocity_measured(3)) add(SensorKind::kGyro, m.t, Vec3(m.nu[3], 0.0, 0.0), true);
  }
  // E7: re-run the filter from the earliest sample that got a reading.
  bool finite = true;
  for (long j = earliest; j <= k; ++j) {
    Slot& s = state_.slots[index(j)];
    finite = fuse(s) && finite;
    if (j < k) {
      Slot& next = state_.slots[index(j + 1)];
      propagate(s, next.prior, next.prior_P);
    }
  }
  state_.corrected = true;
  if (!finite) {
    // Hold: the present estimate is its prior (the bad update is dropped).
    now.post = now.prior;
    now.post_P = now.prior_P;
    return EstimatorStatus::kNumericalError;
  }
  return EstimatorStatus::kOk;
}

EstimatorStatus Estimator::predict(const ActuatedModel& model, const Vec4& u) noexcept {
  Slot& s = slot();
  if (!state_.corrected) {
    s.post = s.prior;
    s.post_P = s.prior_P;
    s.records = 0;
  }
  if (!model.Ad.allFinite() || !model.Bd.allFinite() || !model.dd.allFinite() || !model.Bf.allFinite() ||
      !u.allFinite()) {
    return EstimatorStatus::kNumericalError;
  }
  const Vec4 applied = u.cwiseAbs().cwiseMax(s.post.segment<4>(kThrustStates).cwiseAbs());
  transition(model, s.post[kPsi], applied, s.A, s.B, s.c, s.Q);
  s.u = u;
  Slot& next = state_.slots[index(state_.head + 1)];
  propagate(s, next.prior, next.prior_P);
  next.post = next.prior;
  next.post_P = next.prior_P;
  next.records = 0;
  next.t = s.t + Ts_;
  if (!next.prior.allFinite() || !next.prior_P.allFinite()) return EstimatorStatus::kNumericalError;
  ++state_.head;
  state_.corrected = false;
  return EstimatorStatus::kOk;
}

bool Estimator::restore(const State& s) noexcept {
  if (s.slots.size() != state_.slots.size()) return false;
  std::copy(s.slots.begin(), s.slots.end(), state_.slots.begin());
  state_.head = s.head;
  state_.counts = s.counts;
  state_.corrected = s.corrected;
  return true;
}

}  // namespace uuvmpc
