#pragma once
// Where the command line finds its data files (vehicles/, scenarios/).
#include <filesystem>

namespace uuvmpc::app {

/// The data folder, in this order:
///  1. $UUVMPC_DATA_DIR if it is set (UsageError if it is not a directory);
///  2. <directory of the running executable>/../share/uuvmpc if it exists: the install prefix's
///     share/uuvmpc, or in a build tree build/<preset>/share/uuvmpc (links into the source tree);
///  3. otherwise UsageError, naming where it looked and UUVMPC_DATA_DIR.
/// Never a path compiled into the binary.
std::filesystem::path data_dir();

}  // namespace uuvmpc::app
