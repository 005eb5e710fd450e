#pragma once
#include <string>

namespace uuvmpc::test {

inline std::string source_path(const std::string& relative) { return std::string(UUVMPC_SOURCE_DIR) + "/" + relative; }

inline const char* const kVehicleFiles[] = {"vehicles/jiaolong.toml", "vehicles/bluerov2-heavy.toml",
                                            "vehicles/rexrov.toml"};

}  // namespace uuvmpc::test
