#include "support/test_paths.hpp"

namespace uuvmpc::test {

std::string source_path(const std::string& relative) {
  std::string path = UUVMPC_SOURCE_DIR;
  path += '/';
  path += relative;
  return path;
}

}  // namespace uuvmpc::test
