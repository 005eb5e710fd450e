#include "uuvmpc/io/output_files.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "uuvmpc/io/config_reader.hpp"

namespace uuvmpc::io {

std::string trajectory_csv_header(bool with_reference, const std::vector<std::string>& thruster_names) {
  std::string h = "t";
  for (const char* n : kStateNames) h += fmt::format(",{}", n);
  for (const char* n : kThrustNames) h += fmt::format(",{}", n);
  if (with_reference) {
    for (const char* n : kOutputNames) h += fmt::format(",ref_{}", n);
    h += ",sensor_fault";
  }
  h += ",p,q,phi,theta";
  if (with_reference) {
    for (const char* n : kStateNames) h += fmt::format(",est_err_{}", n);
  }
  for (const std::string& n : thruster_names) h += fmt::format(",f_{}", n);
  for (const std::string& n : thruster_names) h += fmt::format(",c_{}", n);
  return h;
}

void write_text_file(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".partial";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(fmt::format("{}: cannot write file", path));
    out << text;
    if (!out.flush()) throw std::runtime_error(fmt::format("{}: write failed", path));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(fmt::format("{}: cannot write file", path));
  }
}

void write_trajectory_csv(const std::string& path, const std::vector<TrajectorySample>& samples,
                          bool with_reference, const std::vector<std::string>& thruster_names) {
  std::string text = trajectory_csv_header(with_reference, thruster_names) + "\n";
  const std::size_t nt = thruster_names.size();
  text.reserve(samples.size() * (280 + 30 * nt));
  for (const TrajectorySample& s : samples) {
    text += fmt::format("{:.4f}", s.t);
    for (int i = 0; i < 8; ++i) text += fmt::format(",{:.9g}", s.x[i]);
    for (int i = 0; i < 4; ++i) text += fmt::format(",{:.9g}", s.thrust[i]);
    if (with_reference) {
      for (int i = 0; i < 4; ++i) text += fmt::format(",{:.9g}", s.reference[i]);
      text += fmt::format(",{}", s.sensor_fault);
    }
    for (int i = 0; i < 4; ++i) text += fmt::format(",{:.9g}", s.roll_pitch[i]);
    if (with_reference) {
      for (int i = 0; i < 8; ++i) text += fmt::format(",{:.6g}", s.estimate_error[i]);
    }
    if (nt > 0) {
      if (s.thruster_delivered.size() != nt || s.thruster_commanded.size() != nt) {
        throw std::invalid_argument(fmt::format("{}: a sample without one thrust per thruster ({})", path, nt));
      }
      for (double f : s.thruster_delivered) text += fmt::format(",{:.9g}", f);
      for (double c : s.thruster_commanded) text += fmt::format(",{:.9g}", c);
    }
    text += '\n';
  }
  write_text_file(path, text);
}

void write_json_file(const std::string& path, const nlohmann::json& j) { write_text_file(path, j.dump(2) + "\n"); }

void ensure_directory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    // A bad --out is bad input (exit 2), not a bug.
    throw ConfigError(fmt::format("{}: cannot create the output directory ({})", dir,
                                  ec ? ec.message() : std::string("a file of that name is in the way")));
  }
}

}  // namespace uuvmpc::io
