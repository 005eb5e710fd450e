#pragma once
// A CSV file with a header row (trajectory.csv) as columns of numbers by header name, parsed by
// the tests' own code rather than the library's, so that a test of the writer is not a test of
// the writer against itself.
#include <map>
#include <string>
#include <vector>

namespace uuvmpc::test {

/// Every column named in the header row, with one number per data row (an empty vector for a
/// file without data rows). Throws std::runtime_error naming the file and the row for a file that
/// cannot be opened, a row with another number of cells than the header, or a cell that is not a
/// number.
std::map<std::string, std::vector<double>> read_csv_columns(const std::string& path);

}  // namespace uuvmpc::test
