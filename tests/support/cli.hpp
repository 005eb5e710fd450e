#pragma once
// Runs the uuvmpc command line (path from UUVMPC_CLI_PATH) and captures status and output.
#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace uuvmpc::test {

struct CliRun {
  int status = -1;
  std::string out;  // stdout and stderr
};

/// `environment` is prefixed to the command line, e.g. "PATH=/nonexistent"; `cli` is the binary.
inline CliRun run(const std::string& args, const std::string& environment = "",
                  const std::string& cli = UUVMPC_CLI_PATH) {
  const std::string cmd = (environment.empty() ? "" : environment + " ") + cli + " " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) r.out += buf.data();
  const int raw = pclose(p);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

}  // namespace uuvmpc::test
