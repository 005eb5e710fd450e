#pragma once
// Constrained thrust allocation: the wrench a controller asks for -> one thrust per thruster.
//
// Given the allocation matrix B (rows: the wrench components in use, e.g. X Y Z N of the 4-DOF
// model; columns: thrusters, model/thrusters.hpp) and per-thruster limits lo <= f <= hi, the
// allocator solves, with the project's exact dual active-set QP solver (qp/active_set.hpp):
//
//   exact problem        minimise  1/2 sum_i f_i^2
//                        subject to B f = tau,  lo <= f <= hi.
//
// If it is feasible the answer is "exact" (B f = tau to the solver's rounding: the equality rows
// are in its working set). If not, tau is outside the attainable set and the allocator minimises
// the wrench error lexicographically by priority level (AllocationSettings::priority; default:
// heave, roll, pitch and yaw at level 1, surge and sway at level 2), level by level:
//
//   level l, first try   minimise 1/2 |f|^2  s.t. B_G f = tau_G, B_F f = a_F, limits
//            (G: rows of level l, F: rows fixed by earlier levels at their achieved values a_F);
//   if that is infeasible:
//                        minimise 1/2 sum_{j in G} w_j (b_j f - tau_j)^2 + 1/2 eps |f|^2
//                        s.t. B_F f = a_F, limits,
//   then fix a_G = B_G f. Finally  minimise 1/2 |f|^2 s.t. B f = a, limits  (the smallest thrusts
//   that deliver the lexicographically best wrench) -> "saturated".
// The weights w_j = 1 / c_j^2 make the components of one level comparable: c_j is the capacity of
// row j, sum_i |B_ji| max(hi_i, -lo_i) with every thruster healthy (N or N m). eps =
// regularisation x the largest diagonal entry of the level's Hessian keeps it positive definite
// (the solver needs that); its effect on the achieved wrench is of relative order eps. A
// lower-priority level can never spoil a higher one: it is solved with the higher ones fixed.
//
// Limits: lo_i = -max_reverse_i, hi_i = max_forward_i; a thruster's efficiency e_i in [0, 1]
// (set_efficiency; 0 = failed) scales its column of B, and a failed thruster (e_i = 0) gets
// lo = hi = 0. With a previous command (set_previous(f_prev, dt)), each thrust is also held within
// f_prev_i +- rate_i dt (Thruster::rate(): rate_limit, else (max_forward + max_reverse) /
// time_constant; unlimited when both are 0), f_prev first clamped into the limits. The dead band
// and the thrust curve are left to the plant (they are not convex): the allocator commands thrust.
//
// Real-time use: the constructor allocates every workspace; allocate() and reachable() allocate
// nothing, never throw, and return a status the caller must check.
#include <array>
#include <vector>

#include <Eigen/Core>

#include "uuvmpc/core/settings.hpp"
#include "uuvmpc/model/thrusters.hpp"
#include "uuvmpc/qp/active_set.hpp"

namespace uuvmpc {

enum class AllocationStatus {
  kExact,      ///< B f = tau within every limit
  kSaturated,  ///< tau is not attainable; the lexicographically smallest error by priority
  kFailed,     ///< a QP failed (invalid input, iteration cap); thrust() is zero
};
/// The number of AllocationStatus values (the last one is kFailed).
inline constexpr int kAllocationStatusCount = static_cast<int>(AllocationStatus::kFailed) + 1;
/// "exact", "saturated", "failed".
const char* to_string(AllocationStatus status) noexcept;

struct AllocationSettings {
  /// Priority level of each wrench component X Y Z K M N (1 = first). Only the rows in use matter.
  Vec6 priority = (Vec6() << 2, 2, 1, 1, 1, 1).finished();
  /// eps of the error-minimising stages, relative to the largest diagonal entry of their Hessian.
  double regularisation = 1e-9;

  template <class Self, class V>
  static void fields(Self& s, V& v) {
    v.vector("priority", s.priority, Range::closed(1.0, 6.0), "level, 1 = first");
    v.number("regularisation", s.regularisation, Range::closed(1e-13, 1e-3));
  }
  /// Ranges; priority levels must be whole numbers. Throws SettingError.
  void validate() const;
};

class ThrustAllocator {
 public:
  /// `rows`: the wrench components in use (indices into X Y Z K M N, each at most once), e.g.
  /// kAllocationRows4Dof. Throws SettingError for an invalid layout, rows or settings, or an
  /// empty layout.
  ThrustAllocator(ThrusterLayout layout, const std::vector<int>& rows,
                  const AllocationSettings& settings = AllocationSettings{});
  /// The 4-DOF rows X Y Z N.
  explicit ThrustAllocator(ThrusterLayout layout, const AllocationSettings& settings = AllocationSettings{});

  /// Allocates `wrench` (one entry per row in use). Fills thrust(), achieved(), error().
  [[nodiscard]] AllocationStatus allocate(const Eigen::Ref<const Eigen::VectorXd>& wrench) noexcept;
  /// True if `wrench` is attainable within the current limits (the exact problem is feasible).
  /// Leaves thrust() etc. as they were.
  [[nodiscard]] bool reachable(const Eigen::Ref<const Eigen::VectorXd>& wrench) noexcept;

  /// Efficiency of thruster i in [0, 1] (clamped; 0 = failed). Out-of-range i is ignored.
  void set_efficiency(Eigen::Index i, double efficiency) noexcept;
  /// Every thruster back to efficiency 1.
  void reset_health() noexcept;
  /// Rate limit from the previous command (size n, finite) over dt > 0; false (and no change)
  /// otherwise.
  bool set_previous(const Eigen::Ref<const Eigen::VectorXd>& previous, double dt) noexcept;
  void clear_previous() noexcept;

  [[nodiscard]] const Eigen::VectorXd& thrust() const noexcept { return thrust_; }
  /// B f of the last allocate() (the wrench delivered, with the efficiencies).
  [[nodiscard]] const Eigen::VectorXd& achieved() const noexcept { return achieved_; }
  /// wrench - achieved.
  [[nodiscard]] const Eigen::VectorXd& error() const noexcept { return error_; }
  /// The current per-thruster bounds (limits, failures and rate limit combined).
  [[nodiscard]] const Eigen::VectorXd& lower() const noexcept { return lo_; }
  [[nodiscard]] const Eigen::VectorXd& upper() const noexcept { return hi_; }
  /// The rows in use of B with the efficiencies applied (r x n).
  [[nodiscard]] const Eigen::MatrixXd& matrix() const noexcept { return B_; }
  /// Row capacities c_j (see above), r.
  [[nodiscard]] const Eigen::VectorXd& capacity() const noexcept { return capacity_; }
  [[nodiscard]] const std::vector<int>& rows() const noexcept { return rows_; }
  [[nodiscard]] const ThrusterLayout& layout() const noexcept { return layout_; }
  [[nodiscard]] const AllocationSettings& settings() const noexcept { return settings_; }
  [[nodiscard]] Eigen::Index num_thrusters() const noexcept { return n_; }
  [[nodiscard]] Eigen::Index num_rows() const noexcept { return r_; }

 private:
  /// Equality rows: row j of B is held at target(j) when mask_(j) != 0.
  qp::QpStatus solve_min_norm() noexcept;
  qp::QpStatus solve_least_squares(int level) noexcept;
  void build_constraints() noexcept;
  void update_matrix_and_bounds() noexcept;

  ThrusterLayout layout_;
  std::vector<int> rows_;
  AllocationSettings settings_;
  Eigen::Index n_ = 0, r_ = 0;
  Eigen::MatrixXd B_full_;     // r x n, healthy
  Eigen::MatrixXd B_;          // r x n, with efficiency
  Eigen::VectorXd efficiency_; // n
  Eigen::VectorXd limit_lo_, limit_hi_;  // n, from the layout
  Eigen::VectorXd rate_;       // n, N/s (0: unlimited)
  Eigen::VectorXd previous_;   // n
  double dt_ = 0.0;
  bool has_previous_ = false;
  Eigen::VectorXd lo_, hi_;    // n, effective
  Eigen::VectorXd capacity_, weight_;  // r
  Eigen::VectorXi level_;      // r, priority level of each row
  int max_level_ = 1;
  // QP data: n variables, 2r + 2n rows.
  Eigen::MatrixXd H_, A_;
  Eigen::VectorXd g_, b_;
  Eigen::VectorXi mask_;       // r, 1 = equality row in use
  Eigen::VectorXd target_;     // r
  Eigen::VectorXd fixed_value_;// r
  Eigen::VectorXi fixed_;      // r
  qp::ActiveSetSolver solver_;
  Eigen::VectorXd thrust_, achieved_, error_, wrench_;
};

/// Today's common practice, for comparison: f = B^+ tau (Moore-Penrose pseudo-inverse of the
/// allocator's current B), each thrust then clipped into its bounds. Allocates (not for the loop).
Eigen::VectorXd pseudo_inverse_clipped(const ThrustAllocator& allocator, const Eigen::Ref<const Eigen::VectorXd>& wrench);

}  // namespace uuvmpc
