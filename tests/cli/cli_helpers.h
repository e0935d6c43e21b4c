#pragma once
// Running the real mist binary from tests: exit code and combined output, scratch files.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/test_paths.h"

namespace mist::test {

struct RunResult {
    int exit_code = -1;
    std::string output;  // stdout and stderr together
};

inline RunResult run_mist(const std::string& args) {
    const std::string cmd = std::string(MIST_BINARY) + " " + args + " 2>&1";
    RunResult r;
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
    const int status = pclose(p);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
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

inline std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

}  // namespace mist::test
