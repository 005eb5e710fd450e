#pragma once
// Adaptive LQR baseline (docs/baselines.md). Every sample:
//   1. model at the estimate: VehicleModel::lpv(x^) (eq. 5), ZOH with sample time Ts -> Ad, Bd, dd
//   2. augment with the integral of the output error q(k+1) = q(k) + Ts (y(k) - r):
//        A12 = [Ad 0; Ts C I],  B12 = [Bd; 0]          (12 states, C = [0 I])
//   3. DARE (control/riccati.hpp) with Q = diag(state_weight, integral_weight), R = diag(input_weight)
//   4. u = sat(-K [x^ - x_ref; q]),  x_ref = [0 0 0 0 r_f],  heading error wrapped, r_f the
//      reference after a first-order prefilter (reference_filter_time)
//   5. anti-windup: conditional integration, q is frozen in a sample where any DOF saturates
//   6. the StateObserver (eq. 11) is updated with (model, u, y) for the next sample.
#include <string_view>

#include "uuvmpc/control/controller.hpp"
#include "uuvmpc/control/observer.hpp"
#include "uuvmpc/model/discretise.hpp"
#include "uuvmpc/model/dynamics.hpp"

namespace uuvmpc {

/// Eq. 5 at x, ZOH-discretised with sample time Ts (dd from the affine term). No allocation.
DiscreteModel discretise_vehicle(const VehicleModel& model, const Vec8& x, double Ts) noexcept;

struct LqrSettings {
  /// Q on x - x_ref, [u v w r xi eta zeta psi] (>= 0); defaults in docs/baselines.md.
  Vec8 state_weight = default_state_weight();
  /// Q on the integral of the output error [xi eta zeta psi] (> 0).
  Vec4 integral_weight{0.02, 0.02, 0.02, 0.5};
  /// R on [Tx Ty Tz Mz] (> 0): Bryson 1 / u_max^2 by default for vehicles/jiaolong.toml.
  Vec4 input_weight{1.0 / (3490.0 * 3490.0), 1.0 / (870.0 * 870.0), 1.0 / (1750.0 * 1750.0),
                    1.0 / (2790.0 * 2790.0)};
  /// First-order prefilter of the reference [xi eta zeta psi], time constant s (>= 0, 0 = off):
  /// a step is followed without saturating, so the integrators do not wind up (overshoot).
  Vec4 reference_filter_time{10.0, 10.0, 10.0, 10.0};
  ObserverSettings observer;
  int riccati_max_iterations = 80;   ///< > 0
  double riccati_tolerance = 1e-12;  ///< relative change of P, in (0, 1e-3]
  void validate() const;

  static Vec8 default_state_weight() {
    Vec8 w;
    w << 10.0, 10.0, 10.0, 100.0, 0.5, 0.5, 0.5, 5.0;
    return w;
  }
};

class LqrController final : public Controller {
 public:
  /// Copies the model. Throws std::invalid_argument for Ts <= 0 or bad settings.
  LqrController(const VehicleModel& model, double Ts, const LqrSettings& settings = {});
  [[nodiscard]] double sample_time() const noexcept override { return Ts_; }
  [[nodiscard]] std::string_view name() const noexcept override { return "lqr"; }
  /// Resets the observer at x0 (steady-state gain of the model at x0), the integrals to 0.
  void reset(const Vec8& x0, const Vec4& u0) override;
  [[nodiscard]] StepResult step(const Measurement& m, const Vec4& reference) noexcept override;

  [[nodiscard]] const StateObserver& observer() const noexcept { return observer_; }
  [[nodiscard]] const Eigen::Matrix<double, 4, 12>& gain() const noexcept { return K_; }
  [[nodiscard]] const Vec4& integral() const noexcept { return q_; }
  [[nodiscard]] const RiccatiResult& last_riccati() const noexcept { return riccati_; }
  [[nodiscard]] const LqrSettings& settings() const noexcept { return settings_; }

 private:
  VehicleModel model_;
  double Ts_;
  LqrSettings settings_;
  StateObserver observer_;
  Eigen::Matrix<double, 12, 12> Q_ = Eigen::Matrix<double, 12, 12>::Zero();
  Mat4 R_ = Mat4::Zero();
  Eigen::Matrix<double, 12, 12> P_ = Eigen::Matrix<double, 12, 12>::Zero();
  Eigen::Matrix<double, 4, 12> K_ = Eigen::Matrix<double, 4, 12>::Zero();
  RiccatiResult riccati_;
  Vec4 q_ = Vec4::Zero();
  Vec4 r_f_ = Vec4::Zero();
  Vec4 last_ = Vec4::Zero();
};

}  // namespace uuvmpc
