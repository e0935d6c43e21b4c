#pragma once
// Paths the tests read from: the project's own files, the read-only shared material
// (../shared from the project root) and a scratch folder for images written on failure.
#include <filesystem>

namespace mist::test {

inline std::filesystem::path source_dir() {
    return MIST_SOURCE_DIR;
}
inline std::filesystem::path shared_dir() {
    return MIST_SHARED_DIR;
}
inline std::filesystem::path cse168_dir() {
    return shared_dir() / "data" / "cse168";
}
inline std::filesystem::path output_dir() {
    std::filesystem::path p = MIST_TEST_OUTPUT_DIR;
    std::filesystem::create_directories(p);
    return p;
}

}  // namespace mist::test
