#pragma once
#include <string>

namespace uuvmpc::test {

/// The path of a file of the source tree (vehicles/, scenarios/, ...). Out of line
/// (test_paths.cpp): inlined into every test, GCC 12's -Warray-bounds misfires on the string
/// concatenation at -O2.
std::string source_path(const std::string& relative);

inline const char* const kVehicleFiles[] = {"vehicles/jiaolong.toml", "vehicles/bluerov2-heavy.toml",
                                            "vehicles/rexrov.toml", "vehicles/small-rov.toml"};

}  // namespace uuvmpc::test
