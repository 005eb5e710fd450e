#include "uuvmpc/app/data_dir.hpp"

#include <cstdlib>
#include <system_error>

#include <fmt/format.h>

#include "uuvmpc/app/commands.hpp"

namespace uuvmpc::app {

namespace fs = std::filesystem;

fs::path data_dir() {
  std::error_code ec;
  if (const char* env = std::getenv("UUVMPC_DATA_DIR"); env != nullptr) {
    if (!fs::is_directory(env, ec)) {
      throw UsageError(fmt::format("UUVMPC_DATA_DIR='{}' is not a directory (it must name the folder that "
                                   "holds vehicles/ and scenarios/, or be unset)", env));
    }
    return env;
  }
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) {
    throw UsageError(fmt::format("cannot locate the data files: /proc/self/exe: {}; set UUVMPC_DATA_DIR to the "
                                 "folder that holds vehicles/ and scenarios/", ec.message()));
  }
  const fs::path beside = (exe.parent_path() / ".." / "share" / "uuvmpc").lexically_normal();
  if (!fs::is_directory(beside, ec)) {
    throw UsageError(fmt::format("cannot find the data files: looked in {} (beside {}); set UUVMPC_DATA_DIR to "
                                 "the folder that holds vehicles/ and scenarios/", beside.string(), exe.string()));
  }
  return beside;
}

}  // namespace uuvmpc::app
