#include "uuvmpc/qp/prepared_rows.hpp"

#include <algorithm>
#include <cmath>

#include "uuvmpc/qp/row_equilibration.hpp"

namespace uuvmpc::qp {

PreparedRows::PreparedRows(Eigen::Index m, Eigen::Index n, Eigen::Index equalities_begin, Eigen::Index classified_end)
    : A_(Eigen::MatrixXd::Zero(m, n)),
      As_(Eigen::MatrixXd::Zero(m, n)),
      bs_(Eigen::VectorXd::Zero(m)),
      scale_(Eigen::VectorXd::Ones(m)),
      norms_(Eigen::VectorXd::Zero(m)),
      start_(Eigen::VectorXi::Zero(m + 1)),
      cols_(Eigen::VectorXi::Zero(m * n)),
      vals_(Eigen::VectorXd::Zero(m * n)),
      pair_(Eigen::VectorXi::Constant(m, -1)),
      bound_(Eigen::VectorXi::Constant(m, -1)),
      distinct_(Eigen::VectorXi::Zero(m)),
      partner_(Eigen::VectorXi::Constant(m, -1)),
      single_row_(Eigen::VectorXi::Zero(m)),
      single_col_(Eigen::VectorXi::Zero(m)),
      other_row_(Eigen::VectorXi::Zero(m)),
      single_val_(Eigen::VectorXd::Zero(m)),
      prefix_(Eigen::VectorXi::Constant(m, -1)),
      degenerate_(Eigen::VectorXi::Zero(m)),
      seek_(Eigen::VectorXi::Zero(m)),
      order_(Eigen::VectorXi::Zero(m)),
      AsT_(Eigen::MatrixXd::Zero(n, m)),
      equalities_begin_(equalities_begin < 0 ? m : equalities_begin),
      classified_end_(classified_end < 0 ? m : classified_end) {}

bool PreparedRows::zero_rows_feasible(const Eigen::Ref<const Eigen::VectorXd>& b) const noexcept {
  if (zero_count_ == 0) return true;
  double b_scale = row_scale_;
  for (Eigen::Index i = 0; i < classified_end_; ++i) b_scale = std::max(b_scale, std::abs(b(i)));
  const double delta = kDegenerateRhsTolerance * b_scale;
  for (Eigen::Index i = 0; i < A_.rows(); ++i) {
    if (norms_(i) != 0.0) continue;
    const double bi = b(i);
    if (i >= classified_end_) {
      if (bi < 0.0) return false;
    } else if (i >= equalities_begin_) {
      if (!(std::abs(bi) <= delta)) return false;
    } else if (!(bi >= -delta)) {
      return false;
    }
  }
  return true;
}

bool PreparedRows::prepare(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                           bool held) noexcept {
  const Eigen::Index m = A_.rows(), n = A_.cols();
  if (held) {
    bs_ = b.cwiseProduct(scale_);  // powers of two: bit for bit equilibrate_rows' bs
    clamp_zero_rows();
    return false;
  }
  equilibrate_rows(A, b, scale_, As_, bs_, norms_);
  A_ = A;
  // Degenerate rows: zero up to round-off against the largest classified row (true norms:
  // norms_ / scale_ is exact, the scales being powers of two).
  row_scale_ = 0.0;
  for (Eigen::Index i = 0; i < classified_end_; ++i) row_scale_ = std::max(row_scale_, norms_(i) / scale_(i));
  degenerate_count_ = zero_count_ = 0;
  zeroed_ = false;
  for (Eigen::Index i = 0; i < m; ++i) {
    degenerate_(i) = 0;
    if (i < classified_end_ && norms_(i) / scale_(i) <= kDegenerateRowTolerance * row_scale_) {
      degenerate_(i) = 1;
      ++degenerate_count_;
      if (norms_(i) != 0.0) {
        zeroed_ = true;
        As_.row(i).setZero();
        norms_(i) = 0.0;
        scale_(i) = 1.0;
        bs_(i) = b(i);
      }
    }
    if (norms_(i) == 0.0) ++zero_count_;
  }
  equilibrated_ = m > 0 && (scale_.array() != 1.0).any();
  // Raw pointers below: with assertions on (the default preset) Eigen's index checks cost more
  // than these loops' comparisons, and a cold solve of a new A runs them.
  int* start = start_.data();
  int* cols = cols_.data();
  double* vals = vals_.data();
  int* pair = pair_.data();
  int* bound = bound_.data();
  const double* as = As_.data();
  // The CSR in two passes down the columns (As is column-major): the counts of the rows, then
  // each row's nonzeros in column order.
  for (Eigen::Index i = 0; i <= m; ++i) start[i] = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* column = as + j * m;
    for (Eigen::Index i = 0; i < m; ++i) start[i + 1] += column[i] != 0.0 ? 1 : 0;
  }
  for (Eigen::Index i = 0; i < m; ++i) start[i + 1] += start[i];
  int* fill = seek_.data();
  for (Eigen::Index i = 0; i < m; ++i) fill[i] = start[i];
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* column = as + j * m;
    for (Eigen::Index i = 0; i < m; ++i) {
      if (column[i] != 0.0) {
        cols[fill[i]] = static_cast<int>(j);
        vals[fill[i]++] = column[i];
      }
    }
  }
  for (Eigen::Index i = 0; i < m; ++i) bound[i] = start[i + 1] - start[i] == 1 ? cols[start[i]] : -1;
  const int nnz = start[m];
  sparse_ = 2 * static_cast<Eigen::Index>(nnz) <= m * n;
  // Pairs: row i the exact negative of an earlier row k (same pattern, negated values) that is
  // not itself paired and has no partner yet, so that each pair is one two-sided constraint (in
  // the MPC's [-C1; C1; -I; I] the first block rows of -C1 and -I are equal, and each needs its
  // own partner). While pairing, a row already taken as a partner is marked pair_ = kTaken.
  // Only rows with the same count, first column and |first value| can be negatives of each
  // other: the rows are sorted by that key (then by index; std::sort on the index array, in
  // place), and each group of equal keys is paired on its own, its rows in increasing order as
  // the scan of all earlier rows would visit them (O(m log m) instead of O(m^2) comparisons).
  constexpr int kTaken = -2;
  for (Eigen::Index i = 0; i < m; ++i) pair[i] = -1;
  const auto is_equality = [&](Eigen::Index i) { return i >= equalities_begin_ && i < classified_end_; };
  int* order = order_.data();
  Eigen::Index candidates = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (start[i + 1] > start[i] && !is_equality(i)) order[candidates++] = static_cast<int>(i);  // equalities are not paired
  }
  const auto key_less = [start, cols, vals](int a, int c) {
    const int na = start[a + 1] - start[a], nc = start[c + 1] - start[c];
    if (na != nc) return na < nc;
    if (cols[start[a]] != cols[start[c]]) return cols[start[a]] < cols[start[c]];
    const double va = std::abs(vals[start[a]]), vc = std::abs(vals[start[c]]);
    if (va != vc) return va < vc;
    return a < c;
  };
  std::sort(order, order + candidates, key_less);
  const auto same_key = [start, cols, vals](int a, int c) {
    return start[a + 1] - start[a] == start[c + 1] - start[c] && cols[start[a]] == cols[start[c]] &&
           std::abs(vals[start[a]]) == std::abs(vals[start[c]]);
  };
  for (Eigen::Index g = 0; g < candidates;) {
    Eigen::Index end = g + 1;
    while (end < candidates && same_key(order[g], order[end])) ++end;
    for (Eigen::Index q = g + 1; q < end; ++q) {
      const int i = order[q], bi = start[i], ni = start[i + 1] - bi;
      for (Eigen::Index r = g; r < q; ++r) {
        const int k = order[r], bk = start[k];
        if (pair[k] != -1) continue;  // paired, or taken
        bool negative = true;
        for (int t = 0; t < ni && negative; ++t) negative = cols[bi + t] == cols[bk + t] && vals[bi + t] == -vals[bk + t];
        if (negative) {
          pair[i] = k;
          pair[k] = kTaken;
          break;
        }
      }
    }
    g = end;
  }
  for (Eigen::Index i = 0; i < m; ++i) {
    if (pair[i] == kTaken) pair[i] = -1;  // a pair's first row: pair() = -1 as documented
  }
  int* distinct = distinct_.data();
  int* partner = partner_.data();
  distinct_count_ = 0;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (pair[i] >= 0) continue;
    distinct[distinct_count_] = static_cast<int>(i);
    partner[distinct_count_] = -1;
    ++distinct_count_;
  }
  single_count_ = other_count_ = 0;
  for (Eigen::Index c = 0; c < distinct_count_; ++c) {
    const int i = distinct[c];
    if (sparse_ && start[i + 1] - start[i] == 1) {
      single_row_(single_count_) = i;
      single_col_(single_count_) = cols[start[i]];
      single_val_(single_count_) = vals[start[i]];
      ++single_count_;
    } else {
      other_row_(other_count_++) = i;
    }
  }
  // Each second row's first row is in the (increasing) list of distinct rows.
  for (Eigen::Index i = 0; i < m; ++i) {
    if (pair[i] < 0) continue;
    partner[std::lower_bound(distinct, distinct + distinct_count_, pair[i]) - distinct] = static_cast<int>(i);
  }
  // Prefixes among the distinct rows: the longest earlier distinct row whose nonzeros are the
  // first ones of row c (same columns, same values). The MPC's sums of moves C2 are such a chain,
  // each row its predecessor plus one entry. Only the sparse kernels use them.
  int* prefix = prefix_.data();
  for (Eigen::Index c = 0; c < distinct_count_; ++c) {
    prefix[c] = -1;
    if (!sparse_) continue;
    const int i = distinct[c], bi = start[i], ni = start[i + 1] - bi;
    int longest = 0;
    for (Eigen::Index e = 0; e < c; ++e) {
      const int k = distinct[e], bk = start[k], nk = start[k + 1] - bk;
      if (nk == 0 || nk >= ni || nk <= longest) continue;
      if (cols[bi] != cols[bk] || vals[bi] != vals[bk]) continue;
      bool leading = true;
      for (int t = 1; t < nk && leading; ++t) leading = cols[bi + t] == cols[bk + t] && vals[bi + t] == vals[bk + t];
      if (leading) {
        prefix[c] = static_cast<int>(e);
        longest = nk;
      }
    }
  }
  if (!sparse_) AsT_ = As_.transpose();  // the rows contiguous, for the vectorised kernels
  clamp_zero_rows();
  valid_ = true;
  return true;
}

void PreparedRows::clamp_zero_rows() noexcept {
  if (zero_count_ == 0) return;
  // A zero row's b_i < 0 is decided by zero_rows_feasible() on the caller's b (within round-off:
  // the row holds; beyond: infeasible); the solvers work on 0 <= max(b_i, 0), which every
  // threshold test passes.
  for (Eigen::Index i = 0; i < A_.rows(); ++i) {
    if (norms_(i) == 0.0 && bs_(i) < 0.0) bs_(i) = 0.0;
  }
}

// The loops below read through raw pointers: with assertions on (the default preset), every
// operator() of Eigen checks its index, which cost more than the arithmetic of these short rows.
// The indices are the CSR's own (built in prepare), so they are in range by construction.

namespace {
/// sum_t vals[t] x[cols[t]] over one CSR row, in column order.
inline double csr_row_dot(const int* cols, const double* vals, int begin, int end, const double* x) noexcept {
  double sum = 0.0;
  for (int t = begin; t < end; ++t) sum += vals[t] * x[cols[t]];
  return sum;
}
}  // namespace

void PreparedRows::rows_times(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  if (!sparse_) {
    out.noalias() = As_ * x;
    return;
  }
  const Eigen::Index m = As_.rows();
  const int* start = start_.data();
  const int* pair = pair_.data();
  double* o = out.data();
  for (Eigen::Index i = 0; i < m; ++i) {
    // The second row of a pair is the first one negated term by term: its sum is exactly the
    // negated sum (rounding is symmetric), so it is not formed again.
    if (pair[i] >= 0) {
      o[i] = -o[pair[i]];
      continue;
    }
    o[i] = csr_row_dot(cols_.data(), vals_.data(), start[i], start[i + 1], x.data());
  }
}

void PreparedRows::distinct_rows_times(const Eigen::Ref<const Eigen::VectorXd>& x,
                                       Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  double* o = out.data();
  const double* xv = x.data();
  // Simple bounds (one nonzero) first, without an inner loop: the MPC's [-I; I] half.
  const int* single_row = single_row_.data();
  const int* single_col = single_col_.data();
  const double* single_val = single_val_.data();
  for (Eigen::Index c = 0; c < single_count_; ++c) o[single_row[c]] = single_val[c] * xv[single_col[c]];
  const int* other_row = other_row_.data();
  const int* start = start_.data();
  if (!sparse_ && vectorised_) {  // dense rows, the general form: one product down the columns
    out.head(As_.rows()).noalias() = As_ * x;
    return;
  }
  for (Eigen::Index c = 0; c < other_count_; ++c) {
    const int i = other_row[c];
    o[i] = sparse_ ? csr_row_dot(cols_.data(), vals_.data(), start[i], start[i + 1], xv) : As_.row(i).dot(x);
  }
}

void PreparedRows::add_transpose_times(const Eigen::Ref<const Eigen::VectorXd>& lambda,
                                       Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  const Eigen::Index m = As_.rows();
  for (Eigen::Index i = 0; i < m; ++i) {
    const double l = lambda(i);
    if (l == 0.0) continue;  // most multipliers are 0: their rows add exactly nothing
    if (sparse_) {
      for (int t = start_(i); t < start_(i + 1); ++t) out(cols_(t)) += l * vals_(t);
    } else {
      out += l * As_.row(i).transpose();
    }
  }
}

double PreparedRows::row_dot(Eigen::Index i, const Eigen::Ref<const Eigen::VectorXd>& x) const noexcept {
  if (!sparse_) return vectorised_ ? AsT_.col(i).dot(x) : As_.row(i).dot(x);
  return csr_row_dot(cols_.data(), vals_.data(), start_(i), start_(i + 1), x.data());
}

void PreparedRows::distinct_columns_times(const Eigen::MatrixXd& M, Eigen::Ref<Eigen::MatrixXd> W) const noexcept {
  const int* start = start_.data();
  const int* cols = cols_.data();
  const double* vals = vals_.data();
  for (Eigen::Index c = 0; c < distinct_count_; ++c) {
    const int i = distinct_(c);
    const int end = start[i + 1];
    auto out = W.col(c);
    int t = start[i];
    if (t == end) {
      out.setZero();
      continue;
    }
    // Whole columns (contiguous, vectorised) instead of one gathered dot product per entry. A
    // row with a prefix starts from its prefix's column, which holds the same partial sum.
    const int p = prefix_(c);
    if (p >= 0) {
      out = W.col(p);
      t += start[distinct_(p) + 1] - start[distinct_(p)];
    } else {
      out.noalias() = vals[t] * M.col(cols[t]);
      ++t;
    }
    for (; t < end; ++t) out.noalias() += vals[t] * M.col(cols[t]);
  }
}

void PreparedRows::distinct_lower_rows_times(const Eigen::MatrixXd& W, Eigen::Ref<Eigen::MatrixXd> G) const noexcept {
  const int* start = start_.data();
  const int* cols = cols_.data();
  const double* vals = vals_.data();
  const int* rows = distinct_.data();
  const int* prefix = prefix_.data();
  const Eigen::Index u = distinct_count_;
  for (Eigen::Index c = 0; c < u; ++c) {
    const double* w = W.col(c).data();
    double* g = G.col(c).data();
    for (Eigen::Index d = c; d < u; ++d) {
      const int i = rows[d], p = prefix[d];
      if (p >= c) {
        // The prefix's sum (computed above in this column) continued over the remaining nonzeros:
        // the very additions row_dot makes, in its order.
        double sum = g[p];
        for (int t = start[i] + start[rows[p] + 1] - start[rows[p]]; t < start[i + 1]; ++t) sum += vals[t] * w[cols[t]];
        g[d] = sum;
      } else {
        g[d] = csr_row_dot(cols, vals, start[i], start[i + 1], w);
      }
    }
  }
}

void PreparedRows::minus_transpose_times_row(const Eigen::MatrixXd& M, Eigen::Index i,
                                             Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  if (!sparse_) {
    if (vectorised_) {  // the row as a contiguous column of As^T: one product M^T a_i
      out.noalias() = M.transpose() * AsT_.col(i);
      out = -out;
      return;
    }
    for (Eigen::Index j = 0; j < M.cols(); ++j) out(j) = -M.col(j).dot(As_.row(i).transpose());  // no temporary
    return;
  }
  const Eigen::Index cols = M.cols();
  const int begin = start_(i), end = start_(i + 1);
  const int* c = cols_.data();
  const double* v = vals_.data();
  double* o = out.data();
  for (Eigen::Index j = 0; j < cols; ++j) {
    const double* mj = M.col(j).data();
    double sum = 0.0;
    for (int t = begin; t < end; ++t) sum += mj[c[t]] * v[t];
    o[j] = -sum;
  }
}

}  // namespace uuvmpc::qp
