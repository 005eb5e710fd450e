#pragma once
// The constraint rows a solver works on, derived once from A and reused while A stays the same:
// equilibrated, as sparse rows, with their two-sided pairs, prefixes and degenerate rows.
#include <Eigen/Core>

#include "uuvmpc/qp/qp_types.hpp"
#include "uuvmpc/qp/validation.hpp"

namespace uuvmpc::qp {

/// The constraint data a solver derives from A, prepared once and reused while A stays the same
/// (an MPC's constraint matrix is constant from sample to sample; only b changes).
/// prepare(A, b) compares A with the copy it was prepared from (m n comparisons, bit for bit);
/// only when it differs does it redo equilibrate_rows (scale, As, norms) and
///  - the sparse rows of As (CSR: the nonzeros of each row in column order), used by
///    rows_times() and row_dot() when at most half of As is nonzero;
///  - the pairs: pair(i) = k when row i is the exact negative of an earlier row k that has no
///    other partner (two-sided constraints such as [-C2; C2] or [-I; I]; a row and its duplicate
///    each get their own), else -1; simple_bound(i) = j when row i has a
///    single nonzero, in column j, else -1.
/// bs = diag(scale) b every call, except that a zero row's bs_i is max(b_i, 0): its b_i < 0 is
/// decided by zero_rows_feasible() (the caller's b). Results are those of the dense forms up to the order of the
/// summation of the nonzeros (zeros are skipped: 0 x_j adds exactly 0 for finite x). Sizes fixed
/// at construction; nothing is allocated afterwards.
///
/// Degenerate rows (qp_types.hpp, "Degenerate rows"): among the classified rows [0, classified_end),
/// those with ||a_i|| <= kDegenerateRowTolerance max_k ||a_k|| (k < classified_end) are taken as
/// zero rows: As's row, norms_i and the row's nonzeros are zero, scale_i = 1, and degenerate(i)
/// says so. Rows [equalities_begin, classified_end) are equalities (never paired); the rest are
/// inequalities. The defaults (both m) classify every row as an inequality.
class PreparedRows {
 public:
  PreparedRows(Eigen::Index m, Eigen::Index n, Eigen::Index equalities_begin = -1, Eigen::Index classified_end = -1);
  /// True when A was new (the derived data were recomputed). A must be finite and m x n;
  /// `held` must be holds(A) (the solvers ask once per solve, before validating).
  bool prepare(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
               bool held) noexcept;
  /// A is bit for bit the matrix prepared last (which was finite and m x n).
  [[nodiscard]] bool holds(const Eigen::Ref<const Eigen::MatrixXd>& A) const noexcept {
    return valid_ && same_entries(A, A_);
  }
  /// Forget A (e.g. after a rejected problem).
  void invalidate() noexcept { valid_ = false; }
  /// Rows are prepared (by prepare(), since the last invalidate()).
  [[nodiscard]] bool valid() const noexcept { return valid_; }
  /// The A prepared from (meaningful while valid()).
  [[nodiscard]] const Eigen::MatrixXd& A() const noexcept { return A_; }
  [[nodiscard]] const Eigen::MatrixXd& As() const noexcept { return As_; }
  [[nodiscard]] const Eigen::VectorXd& bs() const noexcept { return bs_; }
  [[nodiscard]] const Eigen::VectorXd& scale() const noexcept { return scale_; }
  [[nodiscard]] const Eigen::VectorXd& norms() const noexcept { return norms_; }
  [[nodiscard]] bool equilibrated() const noexcept { return equilibrated_; }
  [[nodiscard]] bool sparse() const noexcept { return sparse_; }
  [[nodiscard]] int pair(Eigen::Index i) const noexcept { return pair_(i); }
  [[nodiscard]] int simple_bound(Eigen::Index i) const noexcept { return bound_(i); }
  /// The rows that are not the second row of a pair, in increasing order: distinct_count() of
  /// them; distinct_row(c) is the c-th, partner(c) the row paired with it (its negative) or -1.
  [[nodiscard]] Eigen::Index distinct_count() const noexcept { return distinct_count_; }
  [[nodiscard]] int distinct_row(Eigen::Index c) const noexcept { return distinct_.data()[c]; }  // c < distinct_count()
  [[nodiscard]] int partner(Eigen::Index c) const noexcept { return partner_.data()[c]; }
  /// All distinct_row(c) and all partner(c), c < distinct_count().
  [[nodiscard]] Eigen::Ref<const Eigen::VectorXi> distinct_rows() const noexcept { return distinct_.head(distinct_count_); }
  [[nodiscard]] Eigen::Ref<const Eigen::VectorXi> partners() const noexcept { return partner_.head(distinct_count_); }
  /// out(i) = As.row(i) x for the distinct rows i only (the other entries of out are left as
  /// they are; a pair's second row is -out(first)).
  void distinct_rows_times(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const noexcept;
  /// out = As x (the second row of each pair as the negated first).
  void rows_times(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const noexcept;
  /// out += As^T lambda, over the rows with lambda_i != 0 (a NaN lambda_i is added, not skipped).
  void add_transpose_times(const Eigen::Ref<const Eigen::VectorXd>& lambda, Eigen::Ref<Eigen::VectorXd> out) const noexcept;
  /// As.row(i) x.
  [[nodiscard]] double row_dot(Eigen::Index i, const Eigen::Ref<const Eigen::VectorXd>& x) const noexcept;
  /// out = -M^T As.row(i)^T for a matrix M with n rows (out has M's column count).
  void minus_transpose_times_row(const Eigen::MatrixXd& M, Eigen::Index i, Eigen::Ref<Eigen::VectorXd> out) const noexcept;
  /// Sparse rows only: column c of W = M As.row(distinct_row(c))^T for every distinct row, M
  /// square, as the combination of the columns of M that the row's nonzeros pick (in their order;
  /// for a mirrored M, entry for entry the same sums as minus_transpose_times_row's, negated).
  /// A row with a prefix (prefix()) starts from its prefix's column.
  void distinct_columns_times(const Eigen::MatrixXd& M, Eigen::Ref<Eigen::MatrixXd> W) const noexcept;
  /// Sparse rows only: the lower triangle of the distinct rows against the columns of W,
  /// G(d, c) = As.row(distinct_row(d)) W.col(c) for d >= c, bit for bit row_dot's sums (a row
  /// with a prefix continues its prefix's sum in the same column).
  void distinct_lower_rows_times(const Eigen::MatrixXd& W, Eigen::Ref<Eigen::MatrixXd> G) const noexcept;
  /// Sparse rows only: the distinct index e < c of the longest distinct row whose nonzeros are
  /// the leading nonzeros of distinct row c (same columns and values, fewer of them), else -1.
  [[nodiscard]] int prefix(Eigen::Index c) const noexcept { return prefix_.data()[c]; }
  /// Row i was taken as a zero row (degenerate, see above; exact zero rows included).
  [[nodiscard]] bool degenerate(Eigen::Index i) const noexcept { return degenerate_.data()[i] != 0; }
  [[nodiscard]] int degenerate_count() const noexcept { return degenerate_count_; }
  /// Dense rows (not sparse()): form row products with vectorised matrix-vector products on a
  /// row-major copy of As (distinct_rows_times, row_dot, minus_transpose_times_row) instead of
  /// one strided dot product per row. The sums are the same up to their order (round-off), so the
  /// MPC's inequality-only path leaves it off (bit for bit as before); the general form turns it
  /// on for its solve.
  void set_vectorised(bool on) noexcept { vectorised_ = on; }
  /// Some degenerate row had nonzero entries: As differs from diag(scale) A there.
  [[nodiscard]] bool zeroed() const noexcept { return zeroed_; }
  /// Whether every zero row (norms_i = 0) holds for this b: a degenerate inequality when
  /// b_i >= -delta, a degenerate equality when |b_i| <= delta (delta: kDegenerateRhsTolerance
  /// max(largest classified row norm, max |b_k| over the classified rows)), an unclassified zero
  /// row when b_i >= 0. True at once when there is no zero row.
  [[nodiscard]] bool zero_rows_feasible(const Eigen::Ref<const Eigen::VectorXd>& b) const noexcept;

 private:
  /// bs_i = max(bs_i, 0) on the zero rows (see prepare()).
  void clamp_zero_rows() noexcept;

  Eigen::MatrixXd A_;       ///< the A prepared from
  Eigen::MatrixXd As_;
  Eigen::VectorXd bs_, scale_, norms_;
  Eigen::VectorXi start_;   ///< m + 1
  Eigen::VectorXi cols_;    ///< m n capacity
  Eigen::VectorXd vals_;    ///< m n capacity
  Eigen::VectorXi pair_, bound_;
  Eigen::VectorXi distinct_, partner_;  ///< m capacity each; distinct_count_ used
  Eigen::Index distinct_count_ = 0;
  /// The distinct rows split for distinct_rows_times: single-nonzero rows (row, column, value),
  /// and the others (row); m capacity each.
  Eigen::VectorXi single_row_, single_col_, other_row_;
  Eigen::VectorXd single_val_;
  Eigen::Index single_count_ = 0, other_count_ = 0;
  Eigen::VectorXi prefix_;  ///< m capacity; prefix(c) for c < distinct_count_
  Eigen::VectorXi degenerate_;  ///< m: 1 for a degenerate row
  Eigen::VectorXi seek_;        ///< m: work of the CSR's construction
  Eigen::VectorXi order_;       ///< m: work of the pairing (rows sorted by their first nonzero)
  Eigen::MatrixXd AsT_;         ///< n x m: As^T (dense rows only)
  bool vectorised_ = false;
  Eigen::Index equalities_begin_, classified_end_;
  int degenerate_count_ = 0;
  int zero_count_ = 0;          ///< rows with norms_i = 0 (degenerate or not classified)
  double row_scale_ = 0.0;      ///< the largest classified row norm
  bool zeroed_ = false;
  bool valid_ = false;
  bool equilibrated_ = false;
  bool sparse_ = false;
};

}  // namespace uuvmpc::qp
