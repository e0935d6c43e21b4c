#pragma once
// One function per subcommand: registers its options on the CLI11 app and the callback that
// runs it. Each callback sets the process exit code through `exit_code`.
#include <CLI/CLI.hpp>

namespace mist::cli {

/// Exit codes shared by every subcommand.
enum ExitCode : int { kOk = 0, kFailure = 1, kBadInput = 2 };

void add_render_command(CLI::App& app, int& exit_code);

}  // namespace mist::cli
