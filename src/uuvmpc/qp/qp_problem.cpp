#include "uuvmpc/qp/qp_problem.hpp"

#include <iomanip>
#include <istream>
#include <limits>
#include <ostream>

namespace uuvmpc::qp {

void write_qp_text(std::ostream& out, const QpProblem& problem) {
  const Eigen::Index n = problem.H.rows();
  const Eigen::Index m = problem.A.rows();
  out << "uuvmpc-qp 1\n# " << problem.name << '\n' << n << ' ' << m << '\n';
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  const Eigen::IOFormat rows(Eigen::StreamPrecision, Eigen::DontAlignCols, " ", "\n");
  out << problem.H.format(rows) << '\n'
      << problem.f.transpose().format(rows) << '\n';
  if (m > 0) {
    out << problem.A.format(rows) << '\n' << problem.b.transpose().format(rows) << '\n';
  }
}

bool read_qp_text(std::istream& in, QpProblem& problem) {
  // Skips '#' comment lines between tokens.
  auto next = [&in](auto& value) -> bool {
    for (;;) {
      in >> std::ws;
      if (in.peek() == '#') {
        in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
        continue;
      }
      return static_cast<bool>(in >> value);
    }
  };
  std::string magic;
  int version = 0;
  long n = 0;
  long m = 0;
  if (!next(magic) || magic != "uuvmpc-qp" || !next(version) || version != 1) return false;
  if (!next(n) || !next(m) || n < 1 || m < 0 || n > 100000 || m > 100000) return false;
  problem.H.resize(n, n);
  problem.f.resize(n);
  problem.A.resize(m, n);
  problem.b.resize(m);
  for (long i = 0; i < n; ++i)
    for (long j = 0; j < n; ++j)
      if (!next(problem.H(i, j))) return false;
  for (long i = 0; i < n; ++i)
    if (!next(problem.f(i))) return false;
  for (long i = 0; i < m; ++i)
    for (long j = 0; j < n; ++j)
      if (!next(problem.A(i, j))) return false;
  for (long i = 0; i < m; ++i)
    if (!next(problem.b(i))) return false;
  problem.x_star.resize(0);
  problem.lambda_star.resize(0);
  problem.num_active = 0;
  return true;
}

}  // namespace uuvmpc::qp
