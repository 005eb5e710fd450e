#include "uuvmpc/io/qp_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

namespace uuvmpc::io {
namespace {

Eigen::MatrixXd read_matrix(const nlohmann::json& j, const std::string& file, const char* key, Eigen::Index cols) {
  if (!j.is_array()) throw ConfigError(fmt::format("{}: key '{}': must be an array of rows", file, key));
  const auto rows = static_cast<Eigen::Index>(j.size());
  Eigen::MatrixXd M(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const auto& row = j[static_cast<std::size_t>(i)];
    if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != cols) {
      throw ConfigError(fmt::format("{}: key '{}': row {} must be an array of {} numbers", file, key, i, cols));
    }
    for (Eigen::Index k = 0; k < cols; ++k) {
      const auto& v = row[static_cast<std::size_t>(k)];
      if (!v.is_number()) throw ConfigError(fmt::format("{}: key '{}[{}][{}]': must be a number", file, key, i, k));
      M(i, k) = v.get<double>();
      if (!std::isfinite(M(i, k))) throw ConfigError(fmt::format("{}: key '{}[{}][{}]': must be finite", file, key, i, k));
    }
  }
  return M;
}

Eigen::VectorXd read_vector(const nlohmann::json& j, const std::string& file, const char* key) {
  if (!j.is_array()) throw ConfigError(fmt::format("{}: key '{}': must be an array of numbers", file, key));
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number()) throw ConfigError(fmt::format("{}: key '{}[{}]': must be a number", file, key, i));
    v[static_cast<Eigen::Index>(i)] = j[i].get<double>();
    if (!std::isfinite(v[static_cast<Eigen::Index>(i)])) {
      throw ConfigError(fmt::format("{}: key '{}[{}]': must be finite", file, key, i));
    }
  }
  return v;
}

/// A bound vector of n entries: numbers, or null for "no bound" (`missing`, an infinity).
Eigen::VectorXd read_bounds(const nlohmann::json& j, const std::string& file, const char* key, Eigen::Index n,
                            double missing) {
  if (!j.is_array()) throw ConfigError(fmt::format("{}: key '{}': must be an array of numbers (null: no bound)", file, key));
  if (static_cast<Eigen::Index>(j.size()) != n) {
    throw ConfigError(fmt::format("{}: key '{}': must have {} elements to match f (got {})", file, key, n, j.size()));
  }
  Eigen::VectorXd v(n);
  for (std::size_t i = 0; i < j.size(); ++i) {
    if (j[i].is_null()) {
      v[static_cast<Eigen::Index>(i)] = missing;
      continue;
    }
    if (!j[i].is_number()) throw ConfigError(fmt::format("{}: key '{}[{}]': must be a number or null", file, key, i));
    v[static_cast<Eigen::Index>(i)] = j[i].get<double>();
    if (!std::isfinite(v[static_cast<Eigen::Index>(i)])) {
      throw ConfigError(fmt::format("{}: key '{}[{}]': must be finite (null: no bound)", file, key, i));
    }
  }
  return v;
}

/// Rows `mkey` with right-hand side `vkey` (both given or neither), at most kMaxQpConstraints.
void read_rows(const nlohmann::json& j, const std::string& file, const char* mkey, const char* vkey, Eigen::Index n,
               Eigen::MatrixXd& M, Eigen::VectorXd& v) {
  if (j.contains(mkey) != j.contains(vkey)) throw ConfigError(fmt::format("{}: keys '{}' and '{}' go together", file, mkey, vkey));
  M.resize(0, n);
  v.resize(0);
  if (!j.contains(mkey)) return;
  const nlohmann::json& jM = j.at(mkey);
  if (jM.is_array() && static_cast<Eigen::Index>(jM.size()) > kMaxQpConstraints) {
    throw ConfigError(fmt::format("{}: key '{}': at most {} rows (got {})", file, mkey, kMaxQpConstraints, jM.size()));
  }
  v = read_vector(j.at(vkey), file, vkey);
  M = read_matrix(jM, file, mkey, n);
  if (M.rows() != v.size()) {
    throw ConfigError(fmt::format("{}: key '{}': has {} rows but '{}' has {} elements", file, mkey, M.rows(), vkey, v.size()));
  }
}

/// One printable line: control bytes (a binary file's, say) become '?'.
std::string printable(std::string_view text) {
  std::string out;
  for (const char c : text) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  return out;
}

/// Parses the whole file. Every failure is a ConfigError naming the file, and the field when the
/// parser had reached one: empty file, syntax error (NaN and Infinity are not JSON), a number
/// out of the range of double (nlohmann's out_of_range.406), a key given twice in one object.
nlohmann::json parse_qp_json(const std::string& file, const std::string& text) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) {
    throw ConfigError(fmt::format("{}: empty file (expected a JSON object with keys H, f and optionally A, b, Aeq, beq, lb, ub)", file));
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
          throw ConfigError(fmt::format("{}: key '{}': given twice", file, printable(field)));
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
    throw ConfigError(fmt::format("{}: JSON syntax error at byte {}{}", file, e.byte, where()));
  } catch (const nlohmann::json::out_of_range& e) {
    // "[json.exception.out_of_range.406] number overflow parsing '-1e400'"
    std::string what = e.what();
    if (const auto bracket = what.find("] "); bracket != std::string::npos) what.erase(0, bracket + 2);
    throw ConfigError(fmt::format("{}: number out of range{}: {}", file, where(), printable(what)));
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(fmt::format("{}: invalid JSON{}: {}", file, where(), printable(e.what())));
  }
}


}  // namespace

QpFileProblem parse_qp_text(const std::string& file, const std::string& text) {
  const nlohmann::json j = parse_qp_json(file, text);
  if (!j.is_object()) throw ConfigError(fmt::format("{}: must hold a JSON object with keys H, f, A, b, Aeq, beq, lb, ub", file));
  for (const auto& [key, value] : j.items()) {
    if (key != "H" && key != "f" && key != "A" && key != "b" && key != "Aeq" && key != "beq" && key != "lb" && key != "ub") {
      // A suggestion only where it is likely a typo: one letter is near every one-letter key.
      const std::vector<std::string> allowed{"H", "f", "A", "b", "Aeq", "beq", "lb", "ub"};
      std::optional<std::string> near;
      for (const std::string& a : allowed) {
        if (key.size() == a.size() && std::equal(key.begin(), key.end(), a.begin(), [](char x, char y) {
              return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
            })) {
          near = a;
        }
      }
      if (!near && key.size() >= 3) near = nearest_name(key, allowed);
      throw ConfigError(fmt::format("{}: unknown key '{}' ({}allowed: H, f, A, b, Aeq, beq, lb, ub)", file, printable(key),
                                    near ? fmt::format("did you mean '{}'? ", *near) : ""));
    }
  }
  // Missing as the TOML readers say it: the key, then what it must hold.
  if (!j.contains("f")) throw ConfigError(fmt::format("{}: key 'f': is required (an array of numbers, one per variable)", file));
  if (!j.contains("H")) throw ConfigError(fmt::format("{}: key 'H': is required (an array of rows, n x n for n = the size of f)", file));
  QpFileProblem p;
  // Sizes are checked before anything of that size is allocated.
  const nlohmann::json& jf = j.at("f");
  if (jf.is_array() && static_cast<Eigen::Index>(jf.size()) > kMaxQpVariables) {
    throw ConfigError(fmt::format("{}: key 'f': at most {} variables (got {})", file, kMaxQpVariables, jf.size()));
  }
  p.f = read_vector(jf, file, "f");
  const Eigen::Index n = p.f.size();
  if (n == 0) throw ConfigError(fmt::format("{}: key 'f': must have at least one element", file));
  const nlohmann::json& jH = j.at("H");
  if (jH.is_array() && static_cast<Eigen::Index>(jH.size()) != n) {
    throw ConfigError(fmt::format("{}: key 'H': must be {} x {} to match f (got {} rows)", file, n, n, jH.size()));
  }
  p.H = read_matrix(jH, file, "H", n);
  read_rows(j, file, "A", "b", n, p.A, p.b);
  read_rows(j, file, "Aeq", "beq", n, p.Aeq, p.beq);
  p.lb.resize(0);
  p.ub.resize(0);
  if (j.contains("lb") || j.contains("ub")) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    p.lb = j.contains("lb") ? read_bounds(j.at("lb"), file, "lb", n, -kInf) : Eigen::VectorXd::Constant(n, -kInf);
    p.ub = j.contains("ub") ? read_bounds(j.at("ub"), file, "ub", n, kInf) : Eigen::VectorXd::Constant(n, kInf);
  }
  return p;
}

QpFileProblem read_qp_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: no such file", path));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw ConfigError(fmt::format("{}: cannot be read", path));
  return parse_qp_text(path, text);
}

}  // namespace uuvmpc::io
