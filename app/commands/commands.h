#pragma once
// One function per subcommand: registers its options on the CLI11 app and the callback that
// runs it. Each callback sets the process exit code through `exit_code`.
#include <CLI/CLI.hpp>
#include <functional>

namespace mist::cli {

/// Exit codes shared by every subcommand.
enum ExitCode : int { kOk = 0, kFailure = 1, kBadInput = 2 };

/// The one catch boundary of a subcommand: InputError -> its located lines and kBadInput,
/// any other exception -> its message and kFailure.
int run_guarded(const std::function<int()>& body);

void add_render_command(CLI::App& app, int& exit_code);
void add_convert_command(CLI::App& app, int& exit_code);
void add_validate_command(CLI::App& app, int& exit_code);
void add_serve_command(CLI::App& app, int& exit_code);
void add_worker_command(CLI::App& app, int& exit_code);
void add_compare_command(CLI::App& app, int& exit_code);
void add_bench_command(CLI::App& app, int& exit_code);

}  // namespace mist::cli
