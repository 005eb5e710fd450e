// The one CSV reader and writer of the io layer (io/csv.hpp): what the writer quotes reads back,
// records keep their line, hand-written files may hold comments.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "uuvmpc/io/config_reader.hpp"
#include "uuvmpc/io/csv.hpp"

namespace {

using uuvmpc::io::ConfigError;
using uuvmpc::io::CsvRecord;
using uuvmpc::io::csv_field;
using uuvmpc::io::parse_csv;
using uuvmpc::io::trim;

TEST(Csv, WrittenFieldsReadBackExactly) {
  const std::vector<std::string> fields = {"plain", "a, b", "say \"hi\"", "", "\"", ",", "x;y", "  spaced  "};
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + csv_field(fields[i]);
  const std::vector<CsvRecord> records = parse_csv(line + "\n" + line + "\r\n", "f.csv");
  ASSERT_EQ(records.size(), 2u);
  for (const CsvRecord& r : records) EXPECT_EQ(r.fields, fields);
  EXPECT_EQ(records[1].line, 2u);
  // Only what needs quotes is quoted; a line break becomes a space, so a record stays on its line.
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field("two\nlines"), "\"two lines\"");
  EXPECT_EQ(parse_csv(csv_field("two\nlines"), "f.csv").at(0).fields, std::vector<std::string>{"two lines"});
}

TEST(Csv, EveryLineIsARecordUnlessCommentsAreAllowed) {
  const std::string text = "# a comment\nt,x\n\n  \t\n0, 1 \n# another\n2,3";
  const std::vector<CsvRecord> raw = parse_csv(text, "f.csv");
  ASSERT_EQ(raw.size(), 7u);  // the last line has no line break but holds a record
  EXPECT_EQ(raw[2].fields, std::vector<std::string>{""});
  EXPECT_EQ(raw[4].fields, (std::vector<std::string>{"0", " 1 "}));
  const std::vector<CsvRecord> kept = parse_csv(text, "f.csv", {.comments = true, .trim_fields = true});
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_EQ(kept[0].line, 2u);
  EXPECT_EQ(kept[1].line, 5u);
  EXPECT_EQ(kept[1].fields, (std::vector<std::string>{"0", "1"}));
  EXPECT_EQ(kept[2].line, 7u);
  EXPECT_TRUE(parse_csv("", "f.csv").empty());
  EXPECT_TRUE(parse_csv("\r", "f.csv").empty());
}

TEST(Csv, AQuotedFieldMustEndOnItsLine) {
  try {
    (void)parse_csv("a,b\n\"open,c\nd\n", "f.csv");
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "f.csv: line 2: a quoted field runs past the end of the line");
  }
  try {
    (void)parse_csv("a,\"b", "f.csv");
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "f.csv: line 1: unterminated quoted field");
  }
}

TEST(Csv, TrimRemovesBlanksAtBothEndsOnly) {
  EXPECT_EQ(trim(" \t a b \r\n"), "a b");
  EXPECT_EQ(trim(" \t\r\n"), "");
  EXPECT_EQ(trim("x"), "x");
}

TEST(Csv, AMissingFileIsNamed) {
  try {
    (void)uuvmpc::io::read_text_file("/nonexistent/runs.csv");
    ADD_FAILURE() << "read";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/runs.csv: no such file");
  }
}

}  // namespace
