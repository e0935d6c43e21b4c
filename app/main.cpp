// The mist executable: subcommand dispatch.
#include <CLI/CLI.hpp>

#include "app/commands/commands.h"

int main(int argc, char** argv) {
    CLI::App app{"mist: a multiple-importance-sampling path tracer and render server"};
    app.set_version_flag("--version", std::string("mist ") + MIST_VERSION);
    app.require_subcommand(1);
    int exit_code = mist::cli::kOk;
    mist::cli::add_render_command(app, exit_code);
    mist::cli::add_convert_command(app, exit_code);
    mist::cli::add_validate_command(app, exit_code);
    mist::cli::add_serve_command(app, exit_code);
    mist::cli::add_worker_command(app, exit_code);
    mist::cli::add_compare_command(app, exit_code);
    mist::cli::add_bench_command(app, exit_code);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int rc = app.exit(e);
        return rc == 0 ? 0 : mist::cli::kBadInput;
    }
    return exit_code;
}
