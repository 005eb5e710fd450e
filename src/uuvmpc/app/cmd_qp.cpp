// `uuvmpc qp FILE.json`: solve one QP  min 1/2 x'Hx + f'x  s.t.  Ax <= b  with either solver.
#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <string_view>
#include <string>
#include <vector>

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/app/commands.hpp"
#include "uuvmpc/qp/active_set.hpp"
#include "uuvmpc/qp/hildreth.hpp"

namespace uuvmpc::app {
namespace {

Eigen::MatrixXd read_matrix(const nlohmann::json& j, const std::string& file, const char* key, Eigen::Index cols) {
  if (!j.is_array()) throw UsageError(fmt::format("{}: key '{}': must be an array of rows", file, key));
  const auto rows = static_cast<Eigen::Index>(j.size());
  Eigen::MatrixXd M(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const auto& row = j[static_cast<std::size_t>(i)];
    if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != cols) {
      throw UsageError(fmt::format("{}: key '{}': row {} must be an array of {} numbers", file, key, i, cols));
    }
    for (Eigen::Index k = 0; k < cols; ++k) {
      const auto& v = row[static_cast<std::size_t>(k)];
      if (!v.is_number()) throw UsageError(fmt::format("{}: key '{}[{}][{}]': must be a number", file, key, i, k));
      M(i, k) = v.get<double>();
      if (!std::isfinite(M(i, k))) throw UsageError(fmt::format("{}: key '{}[{}][{}]': must be finite", file, key, i, k));
    }
  }
  return M;
}

Eigen::VectorXd read_vector(const nlohmann::json& j, const std::string& file, const char* key) {
  if (!j.is_array()) throw UsageError(fmt::format("{}: key '{}': must be an array of numbers", file, key));
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number()) throw UsageError(fmt::format("{}: key '{}[{}]': must be a number", file, key, i));
    v[static_cast<Eigen::Index>(i)] = j[i].get<double>();
    if (!std::isfinite(v[static_cast<Eigen::Index>(i)])) {
      throw UsageError(fmt::format("{}: key '{}[{}]': must be finite", file, key, i));
    }
  }
  return v;
}

/// One printable line: control bytes (a binary file's, say) become '?'.
std::string printable(std::string_view text) {
  std::string out;
  for (const char c : text) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  return out;
}

/// Parses the whole file. Every failure is a UsageError naming the file, and the field when the
/// parser had reached one: empty file, syntax error (NaN and Infinity are not JSON), a number
/// out of the range of double (nlohmann's out_of_range.406), a key given twice in one object.
nlohmann::json parse_qp_json(const std::string& file, const std::string& text) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw UsageError(fmt::format("{}: empty file (expected a JSON object with keys H, f, A, b)", file));
  }
  std::vector<std::set<std::string>> keys;  // keys seen in each open object
  std::string field;                        // the last key read: where the parser is
  const auto where = [&] { return field.empty() ? std::string() : fmt::format(" (in key '{}')", printable(field)); };
  const nlohmann::json::parser_callback_t track = [&](int, nlohmann::json::parse_event_t event,
                                                      nlohmann::json& parsed) {
    switch (event) {
      case nlohmann::json::parse_event_t::object_start: keys.emplace_back(); break;
      case nlohmann::json::parse_event_t::object_end:
        if (!keys.empty()) keys.pop_back();
        break;
      case nlohmann::json::parse_event_t::key: {
        field = parsed.get<std::string>();
        if (!keys.empty() && !keys.back().insert(field).second) {
          throw UsageError(fmt::format("{}: key '{}': given twice", file, printable(field)));
        }
        break;
      }
      default: break;
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, track);
  } catch (const nlohmann::json::parse_error& e) {
    throw UsageError(fmt::format("{}: JSON syntax error at byte {}{}", file, e.byte, where()));
  } catch (const nlohmann::json::out_of_range& e) {
    // "[json.exception.out_of_range.406] number overflow parsing '-1e400'"
    std::string what = e.what();
    if (const auto bracket = what.find("] "); bracket != std::string::npos) what.erase(0, bracket + 2);
    throw UsageError(fmt::format("{}: number out of range{}: {}", file, where(), printable(what)));
  } catch (const nlohmann::json::exception& e) {
    throw UsageError(fmt::format("{}: invalid JSON{}: {}", file, where(), printable(e.what())));
  }
}

}  // namespace

void add_qp_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("qp", "Solve a QP  min 1/2 x'Hx + f'x  s.t.  Ax <= b  read from JSON");
  struct Options {
    std::string file, solver = "active-set";
    int max_sweeps = 0;
    bool textbook = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("FILE", o->file, "JSON file {\"H\": [[...]], \"f\": [...], \"A\": [[...]], \"b\": [...]}; A, b optional")
      ->required();
  cmd->add_option("--solver", o->solver, "hildreth | active-set")
      ->check(CLI::IsMember({"hildreth", "active-set"}))
      ->capture_default_str();
  cmd->add_option("--max-sweeps", o->max_sweeps, "Hildreth's sweep cap (default 500; textbook 38)");
  cmd->add_flag("--textbook", o->textbook, "Hildreth exactly as Wang's textbook: 38 sweeps, stop on small change of lambda");
  cmd->callback([o] {
    std::ifstream in(o->file, std::ios::binary);
    if (!in) throw UsageError(fmt::format("{}: no such file", o->file));
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw UsageError(fmt::format("{}: cannot be read", o->file));
    const nlohmann::json j = parse_qp_json(o->file, text);
    if (!j.is_object()) throw UsageError(fmt::format("{}: must hold a JSON object with keys H, f, A, b", o->file));
    for (const auto& [key, value] : j.items()) {
      if (key != "H" && key != "f" && key != "A" && key != "b") {
        throw UsageError(fmt::format("{}: unknown key '{}' (allowed: H, f, A, b)", o->file, key));
      }
    }
    if (!j.contains("f")) throw UsageError(fmt::format("{}: key 'f' is required", o->file));
    if (!j.contains("H")) throw UsageError(fmt::format("{}: key 'H' is required", o->file));
    const Eigen::VectorXd f = read_vector(j.at("f"), o->file, "f");
    const Eigen::Index n = f.size();
    if (n == 0) throw UsageError(fmt::format("{}: key 'f': must have at least one element", o->file));
    const Eigen::MatrixXd H = read_matrix(j.at("H"), o->file, "H", n);
    if (H.rows() != n) throw UsageError(fmt::format("{}: key 'H': must be {} x {} to match f", o->file, n, n));
    if (j.contains("A") != j.contains("b")) throw UsageError(fmt::format("{}: keys 'A' and 'b' go together", o->file));
    Eigen::MatrixXd A(0, n);
    Eigen::VectorXd b(0);
    if (j.contains("A")) {
      b = read_vector(j.at("b"), o->file, "b");
      A = read_matrix(j.at("A"), o->file, "A", n);
      if (A.rows() != b.size()) {
        throw UsageError(fmt::format("{}: key 'A': has {} rows but 'b' has {} elements", o->file, A.rows(), b.size()));
      }
    }
    std::unique_ptr<qp::QpSolver> solver;
    if (o->solver == "hildreth") {
      qp::HildrethSettings hs = o->textbook ? qp::HildrethSettings::textbook() : qp::HildrethSettings{};
      if (o->max_sweeps < 0) throw UsageError("--max-sweeps: must be >= 1");
      if (o->max_sweeps > 0) hs.max_sweeps = o->max_sweeps;
      solver = std::make_unique<qp::HildrethSolver>(n, A.rows(), hs);
    } else {
      solver = std::make_unique<qp::ActiveSetSolver>(n, A.rows());
    }
    const qp::QpStatus st = solver->solve(H, f, A, b);
    const qp::QpResult& r = solver->result();
    if (st == qp::QpStatus::kInvalid && r.defect != qp::QpDefect::kNumericalFailure) {
      throw UsageError(fmt::format("{}: key 'H': {} (H must be symmetric positive definite)", o->file,
                                   qp::to_string(r.defect)));
    }
    nlohmann::json out;
    out["solver"] = solver->name();
    out["status"] = qp::to_string(st);
    if (st == qp::QpStatus::kInvalid) out["defect"] = qp::to_string(r.defect);  // numerical_failure
    out["x"] = std::vector<double>(r.x.data(), r.x.data() + r.x.size());
    out["lambda"] = std::vector<double>(r.lambda.data(), r.lambda.data() + r.lambda.size());
    out["iterations"] = r.iterations;
    out["objective"] = r.objective;
    out["max_violation"] = r.max_violation;
    out["kkt_residual"] = r.kkt_residual;
    out["active_constraints"] = r.active_constraints;
    fmt::print("{}\n", out.dump(2));
  });
}

}  // namespace uuvmpc::app
