#pragma once
// Paths the tests read from: the project's own files (the course scenes and references among them,
// tests/data/cse168) and a scratch folder for images written on failure.
#include <filesystem>

namespace mist::test {

inline std::filesystem::path source_dir() {
    return MIST_SOURCE_DIR;
}
inline std::filesystem::path cse168_dir() {
    return source_dir() / "tests" / "data" / "cse168";
}
inline std::filesystem::path output_dir() {
    std::filesystem::path p = MIST_TEST_OUTPUT_DIR;
    std::filesystem::create_directories(p);
    return p;
}

}  // namespace mist::test
