#include "support/csv_columns.hpp"

#include <cstddef>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace uuvmpc::test {

namespace {
std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
  return cells;
}
}  // namespace

std::map<std::string, std::vector<double>> read_csv_columns(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("read_csv_columns: cannot open " + path);
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> names = split_cells(line);
  std::map<std::string, std::vector<double>> columns;
  for (const std::string& n : names) columns[n];  // every header column exists, data or not
  for (std::size_t row = 2; std::getline(in, line); ++row) {
    const std::vector<std::string> cells = split_cells(line);
    const std::string where = path + " row " + std::to_string(row);
    if (cells.size() != names.size()) {
      throw std::runtime_error("read_csv_columns: " + where + " has " + std::to_string(cells.size()) +
                               " cells, the header " + std::to_string(names.size()));
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      std::size_t used = 0;
      double value = 0.0;
      try {
        value = std::stod(cells[i], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != cells[i].size()) {
        throw std::runtime_error("read_csv_columns: " + where + " column " + names[i] + ": '" + cells[i] +
                                 "' is not a number");
      }
      columns[names[i]].push_back(value);
    }
  }
  return columns;
}

}  // namespace uuvmpc::test
