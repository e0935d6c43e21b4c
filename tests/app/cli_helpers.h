#pragma once
// Running the real mist binary from tests: exit code and combined output, scratch files.
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/process.h"
#include "tests/support/test_paths.h"

namespace mist::test {

/// The mist binary with `args` (a shell command line after the program name).
inline RunResult run_mist(const std::string& args) {
    return run_command(std::string(MIST_BINARY) + " " + args);
}

inline std::filesystem::path scratch(const std::string& name) {
    const auto dir = output_dir() / "cli";
    std::filesystem::create_directories(dir);
    return dir / name;
}

inline std::filesystem::path write_file(const std::string& name, const std::string& text) {
    const auto p = scratch(name);
    std::ofstream(p) << text;
    return p;
}

inline std::string q(const std::filesystem::path& p) {
    return "'" + p.string() + "'";
}

}  // namespace mist::test
