#pragma once
// CSV text as uuvmpc reads and writes it (a campaign's runs.csv, a reference trajectory file),
// and the trimming of the text of its files and command line.
//
// Quoting as in RFC 4180 ("a, b" and "" for a quote inside quotes), with every record on one
// line: the writer replaces a line break inside a field by a space, and the reader refuses a
// quoted field that runs past its line (it would not survive a write and a read).
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace uuvmpc::io {

/// `text` without its leading and trailing blanks (space, tab, CR, LF).
[[nodiscard]] std::string trim(std::string_view text);

/// One field as written: quoted (a quote doubled) when it holds a comma, a quote or a line
/// break; a line break becomes a space.
[[nodiscard]] std::string csv_field(std::string_view text);

struct CsvOptions {
  /// Skip blank lines and lines whose first non-blank character is '#' (hand-written files).
  bool comments = false;
  /// Trim each field (trim()): "0, 1" has the fields "0" and "1".
  bool trim_fields = false;
};

/// One record and the line of the text it is on (1-based).
struct CsvRecord {
  std::size_t line = 0;
  std::vector<std::string> fields;
};

/// The records of CSV text. Throws ConfigError "path: line N: ..." for a quoted field that runs
/// past the end of its line or is not closed.
[[nodiscard]] std::vector<CsvRecord> parse_csv(std::string_view text, const std::string& path, CsvOptions options = {});

/// The whole content of a file; throws ConfigError "path: no such file" (or "cannot open the
/// file" for one that exists but cannot be read).
[[nodiscard]] std::string read_text_file(const std::string& path);

}  // namespace uuvmpc::io
