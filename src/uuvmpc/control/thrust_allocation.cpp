#include "uuvmpc/control/thrust_allocation.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>
#include <fmt/format.h>

namespace uuvmpc {

const char* to_string(AllocationStatus status) noexcept {
  switch (status) {
    case AllocationStatus::kExact: return "exact";
    case AllocationStatus::kSaturated: return "saturated";
    case AllocationStatus::kFailed: return "failed";
  }
  return "?";
}

void AllocationSettings::validate() const {
  validate_fields(*this);
  for (int j = 0; j < 6; ++j) {
    if (priority[j] != std::round(priority[j])) {
      throw SettingError(fmt::format("priority[{}]", j),
                         fmt::format("must be a whole number 1..6 (got {:g})", priority[j]));
    }
  }
}

namespace {

qp::ActiveSetSettings allocator_qp_settings() {
  qp::ActiveSetSettings s;
  s.primal_tolerance = 1e-12;  // B f = tau to about 1e-12 relative (see qp_types.hpp)
  return s;
}

const ThrusterLayout& checked(const ThrusterLayout& layout) {
  layout.validate();
  if (layout.empty()) throw SettingError("thruster", "the allocator needs at least one [[thruster]]");
  return layout;
}

std::vector<int> checked_rows(const std::vector<int>& rows) {
  if (rows.empty() || rows.size() > 6) throw SettingError("rows", "must name 1 to 6 wrench components");
  std::array<bool, 6> seen{};
  for (const int r : rows) {
    if (r < 0 || r >= 6) throw SettingError("rows", fmt::format("must be indices 0..5 into X Y Z K M N (got {})", r));
    if (seen[static_cast<std::size_t>(r)]) throw SettingError("rows", fmt::format("{} is given twice", kWrenchNames[r]));
    seen[static_cast<std::size_t>(r)] = true;
  }
  return rows;
}

}  // namespace

ThrustAllocator::ThrustAllocator(ThrusterLayout layout, const AllocationSettings& settings)
    : ThrustAllocator(std::move(layout), std::vector<int>(kAllocationRows4Dof.begin(), kAllocationRows4Dof.end()),
                      settings) {}

ThrustAllocator::ThrustAllocator(ThrusterLayout layout, const std::vector<int>& rows,
                                 const AllocationSettings& settings)
    : layout_((checked(layout), std::move(layout))),
      rows_(checked_rows(rows)),
      settings_((settings.validate(), settings)),
      n_(layout_.size()),
      r_(static_cast<Eigen::Index>(rows_.size())),
      solver_(n_, 2 * r_ + 2 * n_, allocator_qp_settings()) {
  const Eigen::MatrixXd B6 = layout_.matrix();
  B_full_.resize(r_, n_);
  for (Eigen::Index j = 0; j < r_; ++j) B_full_.row(j) = B6.row(rows_[static_cast<std::size_t>(j)]);
  B_ = B_full_;
  efficiency_ = Eigen::VectorXd::Ones(n_);
  limit_lo_ = layout_.lower_limits();
  limit_hi_ = layout_.upper_limits();
  rate_.resize(n_);
  for (Eigen::Index i = 0; i < n_; ++i) rate_[i] = layout_.thrusters[static_cast<std::size_t>(i)].rate();
  previous_ = Eigen::VectorXd::Zero(n_);
  lo_ = limit_lo_;
  hi_ = limit_hi_;
  capacity_.resize(r_);
  weight_.resize(r_);
  level_.resize(r_);
  const Eigen::VectorXd reach = limit_hi_.cwiseMax(-limit_lo_);
  max_level_ = 1;
  for (Eigen::Index j = 0; j < r_; ++j) {
    capacity_[j] = B_full_.row(j).cwiseAbs().dot(reach);
    weight_[j] = capacity_[j] > 0.0 ? 1.0 / (capacity_[j] * capacity_[j]) : 1.0;
    level_[j] = static_cast<int>(settings_.priority[rows_[static_cast<std::size_t>(j)]]);
    max_level_ = std::max(max_level_, level_[j]);
  }
  const Eigen::Index m = 2 * r_ + 2 * n_;
  H_ = Eigen::MatrixXd::Identity(n_, n_);
  g_ = Eigen::VectorXd::Zero(n_);
  A_ = Eigen::MatrixXd::Zero(m, n_);
  b_ = Eigen::VectorXd::Ones(m);
  A_.block(2 * r_, 0, n_, n_).setIdentity();
  A_.block(2 * r_ + n_, 0, n_, n_) = -Eigen::MatrixXd::Identity(n_, n_);
  mask_ = Eigen::VectorXi::Zero(r_);
  target_ = Eigen::VectorXd::Zero(r_);
  fixed_value_ = Eigen::VectorXd::Zero(r_);
  fixed_ = Eigen::VectorXi::Zero(r_);
  thrust_ = Eigen::VectorXd::Zero(n_);
  achieved_ = Eigen::VectorXd::Zero(r_);
  error_ = Eigen::VectorXd::Zero(r_);
  wrench_ = Eigen::VectorXd::Zero(r_);
  update_matrix_and_bounds();
}

void ThrustAllocator::set_efficiency(Eigen::Index i, double efficiency) noexcept {
  if (i < 0 || i >= n_) return;
  efficiency_[i] = std::isfinite(efficiency) ? std::clamp(efficiency, 0.0, 1.0) : 0.0;
  update_matrix_and_bounds();
}

void ThrustAllocator::reset_health() noexcept {
  efficiency_.setOnes();
  update_matrix_and_bounds();
}

bool ThrustAllocator::set_previous(const Eigen::Ref<const Eigen::VectorXd>& previous, double dt) noexcept {
  if (previous.size() != n_ || !previous.allFinite() || !std::isfinite(dt) || !(dt > 0.0)) return false;
  previous_ = previous.cwiseMax(limit_lo_).cwiseMin(limit_hi_);
  dt_ = dt;
  has_previous_ = true;
  update_matrix_and_bounds();
  return true;
}

void ThrustAllocator::clear_previous() noexcept {
  has_previous_ = false;
  update_matrix_and_bounds();
}

void ThrustAllocator::update_matrix_and_bounds() noexcept {
  for (Eigen::Index i = 0; i < n_; ++i) {
    B_.col(i) = efficiency_[i] * B_full_.col(i);
    double lo = limit_lo_[i], hi = limit_hi_[i];
    if (has_previous_ && rate_[i] > 0.0) {
      lo = std::max(lo, previous_[i] - rate_[i] * dt_);
      hi = std::min(hi, previous_[i] + rate_[i] * dt_);
    }
    if (efficiency_[i] == 0.0) lo = hi = 0.0;  // a failed thruster is commanded nothing
    lo_[i] = lo;
    hi_[i] = hi;
  }
}

void ThrustAllocator::build_constraints() noexcept {
  for (Eigen::Index j = 0; j < r_; ++j) {
    if (mask_[j] != 0) {
      A_.row(j) = B_.row(j);
      A_.row(r_ + j) = -B_.row(j);
      b_[j] = target_[j];
      b_[r_ + j] = -target_[j];
    } else {  // 0^T f <= 1: a row that never binds
      A_.row(j).setZero();
      A_.row(r_ + j).setZero();
      b_[j] = 1.0;
      b_[r_ + j] = 1.0;
    }
  }
  b_.segment(2 * r_, n_) = hi_;
  b_.segment(2 * r_ + n_, n_) = -lo_;
}

qp::QpStatus ThrustAllocator::solve_min_norm() noexcept {
  H_.setIdentity();
  g_.setZero();
  build_constraints();
  return solver_.solve(H_, g_, A_, b_);
}

qp::QpStatus ThrustAllocator::solve_least_squares(int level) noexcept {
  H_.setZero();
  g_.setZero();
  for (Eigen::Index j = 0; j < r_; ++j) {
    if (level_[j] != level) continue;
    for (Eigen::Index a = 0; a < n_; ++a) {
      const double wa = weight_[j] * B_(j, a);
      g_[a] -= wa * wrench_[j];
      for (Eigen::Index c = 0; c < n_; ++c) H_(a, c) += wa * B_(j, c);
    }
  }
  const double largest = H_.diagonal().maxCoeff();  // 0 when every row of the level is unactuated
  const double eps = settings_.regularisation * (largest > 0.0 ? largest : 1.0);
  H_.diagonal().array() += eps;
  build_constraints();
  return solver_.solve(H_, g_, A_, b_);
}

bool ThrustAllocator::reachable(const Eigen::Ref<const Eigen::VectorXd>& wrench) noexcept {
  if (wrench.size() != r_ || !wrench.allFinite()) return false;
  mask_.setOnes();
  target_ = wrench;
  return solve_min_norm() == qp::QpStatus::kSolved;
}

AllocationStatus ThrustAllocator::allocate(const Eigen::Ref<const Eigen::VectorXd>& wrench) noexcept {
  auto fail = [&] {
    thrust_.setZero();
    achieved_.setZero();
    error_.setZero();
    return AllocationStatus::kFailed;
  };
  if (wrench.size() != r_ || !wrench.allFinite()) return fail();
  wrench_ = wrench;
  const qp::QpResult& res = solver_.result();

  AllocationStatus status = AllocationStatus::kExact;
  mask_.setOnes();
  target_ = wrench_;
  const qp::QpStatus exact = solve_min_norm();
  if (exact == qp::QpStatus::kSolved) {
    thrust_ = res.x;
  } else if (exact != qp::QpStatus::kInfeasible) {
    return fail();
  } else {
    status = AllocationStatus::kSaturated;
    fixed_.setZero();
    bool have = false;
    bool complete = true;
    for (int level = 1; level <= max_level_; ++level) {
      bool any = false;
      for (Eigen::Index j = 0; j < r_; ++j) any = any || level_[j] == level;
      if (!any) continue;
      // 1. This level exactly, the earlier ones held.
      for (Eigen::Index j = 0; j < r_; ++j) {
        mask_[j] = (fixed_[j] != 0 || level_[j] == level) ? 1 : 0;
        target_[j] = fixed_[j] != 0 ? fixed_value_[j] : wrench_[j];
      }
      const qp::QpStatus st = solve_min_norm();
      if (st == qp::QpStatus::kSolved) {
        thrust_ = res.x;
        have = true;
        for (Eigen::Index j = 0; j < r_; ++j) {
          if (level_[j] == level) {
            fixed_[j] = 1;
            fixed_value_[j] = wrench_[j];
          }
        }
        continue;
      }
      if (st != qp::QpStatus::kInfeasible) {
        if (!have) return fail();
        complete = false;
        break;
      }
      // 2. The smallest weighted error of this level, the earlier ones held.
      for (Eigen::Index j = 0; j < r_; ++j) {
        mask_[j] = fixed_[j];
        target_[j] = fixed_value_[j];
      }
      if (solve_least_squares(level) != qp::QpStatus::kSolved) {
        if (!have) return fail();
        complete = false;  // rounding made the held rows look infeasible: keep the last answer
        break;
      }
      thrust_ = res.x;
      have = true;
      for (Eigen::Index j = 0; j < r_; ++j) {
        if (level_[j] == level) {
          fixed_[j] = 1;
          fixed_value_[j] = B_.row(j).dot(thrust_);
        }
      }
    }
    // 3. The smallest thrusts that deliver the wrench found.
    if (complete) {
      mask_.setOnes();
      target_ = fixed_value_;
      if (solve_min_norm() == qp::QpStatus::kSolved) thrust_ = res.x;
    }
  }
  thrust_ = thrust_.cwiseMax(lo_).cwiseMin(hi_);  // removes the solver's rounding (<= 1e-12 relative)
  achieved_.noalias() = B_ * thrust_;
  error_ = wrench_ - achieved_;
  return status;
}

Eigen::VectorXd pseudo_inverse_clipped(const ThrustAllocator& allocator,
                                       const Eigen::Ref<const Eigen::VectorXd>& wrench) {
  const Eigen::MatrixXd pinv = allocator.matrix().completeOrthogonalDecomposition().pseudoInverse();
  const Eigen::VectorXd f = pinv * wrench;
  return f.cwiseMax(allocator.lower()).cwiseMin(allocator.upper());
}

}  // namespace uuvmpc
