#include "uuvmpc/io/csv.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "uuvmpc/io/config_reader.hpp"

namespace uuvmpc::io {

std::string trim(std::string_view text) {
  const auto a = text.find_first_not_of(" \t\r\n");
  if (a == std::string_view::npos) return {};
  const auto b = text.find_last_not_of(" \t\r\n");
  return std::string(text.substr(a, b - a + 1));
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(text);
  std::string q = "\"";
  for (const char c : text) {
    if (c == '"') q += "\"\"";
    else if (c == '\n' || c == '\r') q += ' ';
    else q += c;
  }
  return q + "\"";
}

namespace {

/// True for a line a hand-written file may hold between records: blank or a '#' comment.
bool comment_or_blank(std::string_view line) {
  const auto a = line.find_first_not_of(" \t\r");
  return a == std::string_view::npos || line[a] == '#';
}

/// The fields of one line (without its '\n'); `ended`: the line had its '\n'.
std::vector<std::string> split_record(std::string_view line, bool ended, const std::string& path, std::size_t line_no) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else if (c == '\r') {
        throw ConfigError(fmt::format("{}: line {}: a quoted field runs past the end of the line", path, line_no));
      } else {
        field += c;
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.push_back(std::move(field));
      field.clear();
    } else if (c != '\r') {
      field += c;
    }
  }
  if (quoted) {
    throw ConfigError(ended ? fmt::format("{}: line {}: a quoted field runs past the end of the line", path, line_no)
                            : fmt::format("{}: line {}: unterminated quoted field", path, line_no));
  }
  fields.push_back(std::move(field));
  return fields;
}

}  // namespace

std::vector<CsvRecord> parse_csv(std::string_view text, const std::string& path, CsvOptions options) {
  std::vector<CsvRecord> records;
  std::size_t start = 0, line_no = 1;
  while (start < text.size()) {
    const auto end = text.find('\n', start);
    const bool ended = end != std::string_view::npos;
    const std::string_view line = text.substr(start, ended ? end - start : std::string_view::npos);
    start = ended ? end + 1 : text.size();
    // The last line without its '\n' is a record only when it holds something.
    const bool skip = (options.comments && comment_or_blank(line)) ||
                      (!ended && line.find_first_not_of('\r') == std::string_view::npos);
    if (!skip) {
      CsvRecord r{line_no, split_record(line, ended, path, line_no)};
      if (options.trim_fields) {
        for (std::string& f : r.fields) f = trim(f);
      }
      records.push_back(std::move(r));
    }
    ++line_no;
  }
  return records;
}

std::string read_text_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw ConfigError(fmt::format("{}: no such file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open the file", path));
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace uuvmpc::io
