// `uuvmpc qp-study`: placeholder, being written.
#include "uuvmpc/app/commands.hpp"

namespace uuvmpc::app {
void add_qp_study_command(CLI::App& app) { app.add_subcommand("qp-study", "(being written)"); }
}  // namespace uuvmpc::app
