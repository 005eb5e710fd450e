#pragma once
// The free surface at zeta = 0: a hull partly above it loses the buoyancy of its emerged volume
// (docs/equations.md, "Free surface"). A property of the world, so of the plant only: the
// controllers' model and MPC know nothing of it (their estimator's slow force absorbs it).
//
// The hull is taken as a vertical prism of height h centred on the centre of buoyancy (the
// body origin, whose depth is the state's zeta, positive down). Hydrostatics (Archimedes; as
// the heave restoring force of a box-shaped hull, Fossen 2011, sec. 4.2):
//   emerged fraction   f(zeta) = clamp((h/2 - zeta) / h, 0, 1)
//                      (0: top at or below the surface; 1: bottom at or above it)
//   buoyancy           B = W - (W - B),  W = m g0, W - B = the vehicle's net_buoyancy
//                      (the file's net buoyancy is that of the fully submerged hull)
//   heave force        W - B (1 - f) = (W - B) + f B   (earth vertical, down positive):
//                      the plant adds F_s = f B to the submerged model's force.
// A buoyant vehicle (B > W) with no thrust comes to rest where (W - B) + f B = 0:
//   f* = (B - W) / B,   zeta* = h (1/2 - f*)   (partly emerged, never fully: f* < 1).
// While partly emerged the surface is a heave spring of stiffness dF_s/dzeta = -B / h.
//
// f is piecewise linear in zeta, so F_s is continuous with kinks at zeta = +-h/2 (no jump):
// RK4 loses order only in the one step that crosses a kink (measured in
// tests/sim/free_surface_test.cpp: dt = 0.01 s and 0.001 s agree to 2.5e-7 m after the crossing;
// no smoothing needed). Left out: the emerged hull keeps the
// added mass and damping of the submerged one (in reality both fall, and wave-making damping
// appears); waves; with roll and pitch (6-DOF plant) f is taken from the CB's depth alone (the
// tilted hull's shape is ignored), F_s acts vertically through the CB, and the waterplane's
// restoring moments and the shift of the CB of the submerged part are left out.
#include <algorithm>
#include <cmath>

#include "uuvmpc/model/six_dof.hpp"  // kGravity
#include "uuvmpc/model/vehicle.hpp"

namespace uuvmpc {

struct FreeSurface {
  bool enabled = false;
  double height = 1.0;    ///< h, m (> 0)
  double buoyancy = 0.0;  ///< B of the fully submerged hull, N (>= 0)

  /// The surface of `vehicle` (its hull_height(), B = m g0 - net_buoyancy, clamped at 0).
  [[nodiscard]] static FreeSurface of(const Vehicle& vehicle, bool enabled) noexcept {
    FreeSurface s;
    s.enabled = enabled;
    s.height = vehicle.hull_height();
    s.buoyancy = std::max(0.0, vehicle.mass * kGravity - vehicle.net_buoyancy);
    return s;
  }
  /// f(zeta), 0 when disabled.
  [[nodiscard]] double emerged_fraction(double zeta) const noexcept {
    if (!enabled) return 0.0;
    return std::clamp((0.5 * height - zeta) / height, 0.0, 1.0);
  }
  /// F_s = f B, the buoyancy lost above the surface: an earth-vertical force, N, down positive.
  [[nodiscard]] double lost_buoyancy(double zeta) const noexcept { return emerged_fraction(zeta) * buoyancy; }
  /// zeta* of a buoyant hull at rest with no thrust (NaN if it is not buoyant: it sinks).
  [[nodiscard]] double floating_depth(double net_buoyancy) const noexcept {
    if (!(net_buoyancy < 0.0) || !(buoyancy > 0.0)) return std::nan("");
    return height * (0.5 - (-net_buoyancy) / buoyancy);
  }
};

}  // namespace uuvmpc
