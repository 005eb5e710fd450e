// docs/nmpc.md's tables (the LPV MPC against the nonlinear MPC) are what `uuvmpc compare` and
// `uuvmpc campaign` print today: each table is rebuilt from the command its marker names, as
// scripts/update-nmpc.py builds it, and compared cell by cell, all but compare's two time columns
// (step and feedback time: wall times, never pinned). The campaign copies under campaigns/nmpc-*.toml are the
// shipped campaigns with other controllers only, and their mpc rows are docs/results.md's.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "support/cli.hpp"
#include "support/temp_files.hpp"
#include "support/test_paths.hpp"

namespace uuvmpc {
namespace {
namespace fs = std::filesystem;

const std::string kBegin = "<!-- nmpc-table: ";
const std::string kEnd = "<!-- nmpc-table:end -->";

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

/// The first block of '|' lines at or after `start`.
std::vector<std::string> table_after(const std::vector<std::string>& lines, std::size_t start) {
  std::size_t i = start;
  while (i < lines.size() && lines[i].rfind('|', 0) != 0) ++i;
  std::vector<std::string> out;
  for (; i < lines.size() && lines[i].rfind('|', 0) == 0; ++i) out.push_back(lines[i]);
  return out;
}

std::size_t index_of(const std::vector<std::string>& lines, const std::string& line) {
  return static_cast<std::size_t>(std::find(lines.begin(), lines.end(), line) - lines.begin());
}

std::vector<std::string> cells(const std::string& row) {
  std::vector<std::string> out;
  std::istringstream in(row);
  std::string cell;
  std::getline(in, cell, '|');  // before the first '|'
  while (std::getline(in, cell, '|')) {
    const auto a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
    out.push_back(a == std::string::npos ? std::string() : cell.substr(a, b - a + 1));
  }
  return out;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// The table as scripts/update-nmpc.py makes it from the command's output folder.
std::vector<std::string> rebuilt_table(const std::string& args) {
  const fs::path dir = test::fresh_dir("uuvmpc-nmpc-doc-test", std::to_string(std::hash<std::string>{}(args)));
  const bool campaign = args.rfind("campaign ", 0) == 0;
  // The doc writes the file relative to the source tree, where the script runs.
  const std::size_t file = args.find(' ') + 1, file_end = args.find(' ', file);
  const std::string command = args.substr(0, file) + test::source_path(args.substr(file, file_end - file)) +
                              (file_end == std::string::npos ? std::string() : args.substr(file_end));
  const test::CliRun r = test::run(command + " --no-plots --out " + dir.string() + (campaign ? " --jobs 2" : ""));
  EXPECT_EQ(r.status, 0) << r.out;
  std::vector<std::string> out;
  if (!campaign) {
    const std::vector<std::string> md = lines_of(test::read_file((dir / "comparison.md").string()));
    out = table_after(md, 0);
    const std::size_t legs = index_of(md, "## Step legs");
    if (legs < md.size()) {
      out.emplace_back();
      for (const std::string& l : table_after(md, legs)) out.push_back(l);
    }
    return out;
  }
  const std::vector<std::string> md = lines_of(test::read_file((dir / "summary.md").string()));
  const std::vector<std::string> overview = table_after(md, index_of(md, "## Overview"));
  out = overview;
  out.emplace_back();
  out.emplace_back("| controller | metric | n | p5 | p50 | p95 | max |");
  out.emplace_back("|---|---|---|---|---|---|---|");
  for (std::size_t k = 2; k < overview.size(); ++k) {
    const std::string controller = cells(overview[k]).at(0);
    const std::vector<std::string> rows = table_after(md, index_of(md, "## " + controller));
    for (std::size_t j = 2; j < rows.size(); ++j) {
      const std::string metric = cells(rows[j]).at(0);
      if (metric == "steps" || metric == "status.ok" || ends_with(metric, ".iae") || ends_with(metric, ".effort")) {
        out.push_back("| " + controller + " " + rows[j]);
      }
    }
  }
  return out;
}

/// The doc's table under the marker of `args`; empty when there is none.
std::vector<std::string> doc_table(const std::string& args) {
  const std::vector<std::string> doc = lines_of(test::read_file(test::source_path("docs/nmpc.md")));
  const std::size_t at = index_of(doc, kBegin + args + " -->");
  std::vector<std::string> out;
  for (std::size_t i = at + 1; i < doc.size() && doc[i] != kEnd; ++i) out.push_back(doc[i]);
  return out;
}

/// Every command the doc's markers name, in order.
std::vector<std::string> doc_commands() {
  std::vector<std::string> out;
  for (const std::string& l : lines_of(test::read_file(test::source_path("docs/nmpc.md")))) {
    if (l.rfind(kBegin, 0) == 0 && ends_with(l, " -->")) out.push_back(l.substr(kBegin.size(), l.size() - kBegin.size() - 4));
  }
  return out;
}

// The columns in microseconds (the last two of compare's summary table: step and feedback
// times) are wall times.
bool timing_column(const std::vector<std::string>& header, std::size_t column) {
  return column < header.size() && ends_with(header[column], "(us)");
}

const std::vector<std::string> kTables = {
    "compare scenarios/depth.toml --controllers mpc,nmpc",
    "compare scenarios/heading.toml --controllers mpc,nmpc",
    "compare scenarios/hover.toml --controllers mpc,nmpc",
    "compare scenarios/dive-5m.toml --controllers mpc,nmpc",
    "compare scenarios/turn-90-at-1ms.toml --controllers mpc,nmpc",
    "compare scenarios/mission-lawnmower-1ms.toml --controllers mpc,nmpc",
    "compare scenarios/robust-6dof.toml --controllers mpc,nmpc",
    "campaign campaigns/nmpc-robust-jiaolong.toml",
    // The full 500 runs of the navigation campaign take about 2 minutes on 2 cores: the test
    // rebuilds the table of its first 100 runs, which the doc shows beside the full one.
    "campaign campaigns/nmpc-navigation-jiaolong.toml --shard 1/5",
};

TEST(NmpcDoc, NamesTheTablesThisTestChecksAndTheFullNavigationCampaign) {
  std::vector<std::string> expected = kTables;
  expected.insert(expected.end() - 1, "campaign campaigns/nmpc-navigation-jiaolong.toml");
  EXPECT_EQ(doc_commands(), expected);
}

class NmpcDocTable : public ::testing::TestWithParam<std::string> {};

TEST_P(NmpcDocTable, IsWhatUuvmpcPrintsTodayButTheWallTimes) {
  const std::vector<std::string> doc = doc_table(GetParam());
  ASSERT_FALSE(doc.empty()) << "docs/nmpc.md has no table for `" << GetParam() << "`";
  const std::vector<std::string> now = rebuilt_table(GetParam());
  ASSERT_EQ(doc.size(), now.size()) << "docs/nmpc.md's table differs from `uuvmpc " << GetParam()
                                    << "`; run scripts/update-nmpc.sh";
  std::vector<std::string> header;
  for (std::size_t i = 0; i < now.size(); ++i) {
    const std::vector<std::string> a = cells(doc[i]), b = cells(now[i]);
    const bool header_row = i == 0 || now[i - 1].empty();
    if (header_row) header = b;
    ASSERT_EQ(a.size(), b.size()) << "row " << i << ":\n" << doc[i] << "\n" << now[i];
    for (std::size_t c = 0; c < b.size(); ++c) {
      if (!header_row && timing_column(header, c)) continue;
      EXPECT_EQ(a[c], b[c]) << "`uuvmpc " << GetParam() << "`, row " << i << ", column '"
                            << (c < header.size() ? header[c] : "?") << "' (run scripts/update-nmpc.sh):\n"
                            << doc[i] << "\n" << now[i];
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Tables, NmpcDocTable, ::testing::ValuesIn(kTables), [](const auto& p) {
  std::string name = p.param.substr(p.param.find(' ') + 1);
  name = name.substr(name.find('/') + 1);
  name = name.substr(0, name.find(".toml")) + (p.param.find("--shard") != std::string::npos ? "_first_100" : "");
  std::replace_if(name.begin(), name.end(), [](char ch) { return !std::isalnum(static_cast<unsigned char>(ch)); }, '_');
  return name;
});

// campaigns/nmpc-<name>.toml is campaigns/<name>.toml with controllers = ["mpc", "nmpc"]: the
// same lines but the comments and that one.
TEST(NmpcDoc, TheCampaignCopiesDifferFromTheShippedOnesInTheirControllersOnly) {
  const auto body = [](const std::string& file, std::string* controllers) {
    std::string out;
    for (const std::string& l : lines_of(test::read_file(test::source_path(file)))) {
      if (l.rfind('#', 0) == 0) continue;
      if (l.rfind("controllers = ", 0) == 0) {
        *controllers = l;
        continue;
      }
      out += l + "\n";
    }
    return out;
  };
  for (const char* name : {"robust-jiaolong", "navigation-jiaolong"}) {
    std::string shipped_controllers, copy_controllers;
    const std::string shipped = body(std::string("campaigns/") + name + ".toml", &shipped_controllers);
    const std::string copy = body(std::string("campaigns/nmpc-") + name + ".toml", &copy_controllers);
    EXPECT_FALSE(shipped.empty()) << name;
    EXPECT_EQ(copy, shipped) << name;
    EXPECT_EQ(copy_controllers, "controllers = [\"mpc\", \"nmpc\"]") << name;
  }
}

// The copies' mpc rows are those of docs/results.md (the same runs of the same controller).
TEST(NmpcDoc, TheCampaignsMpcRowsAreThoseOfResultsMd) {
  const std::string results = test::read_file(test::source_path("docs/results.md"));
  for (const char* args : {"campaign campaigns/nmpc-robust-jiaolong.toml", "campaign campaigns/nmpc-navigation-jiaolong.toml"}) {
    const std::vector<std::string> doc = doc_table(args);
    ASSERT_GT(doc.size(), 2u) << args;
    EXPECT_EQ(doc[2].rfind("| mpc | 500 |", 0), 0u) << doc[2];
    EXPECT_NE(results.find(doc[2] + "\n"), std::string::npos) << args << ": " << doc[2];
  }
}

}  // namespace
}  // namespace uuvmpc
