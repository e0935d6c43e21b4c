#include "formats/scene_files.h"

#include <system_error>

namespace mist {

std::optional<std::filesystem::path> resolve_scene_file(const std::filesystem::path& base,
                                                        const std::string& reference,
                                                        std::string& why) {
    namespace fs = std::filesystem;
    const fs::path ref(reference);
    if (reference.empty() || ref.is_absolute() || ref.has_root_name() || ref.has_root_directory()) {
        why = "must be a relative path inside the scene folder, got '" + reference + "'";
        return std::nullopt;
    }
    for (const auto& part : ref) {
        if (part == "..") {
            why = "must not leave the scene folder ('..' in '" + reference + "')";
            return std::nullopt;
        }
    }
    std::error_code ec;
    const fs::path root = fs::canonical(base.empty() ? fs::path(".") : base, ec);
    if (ec) {
        why = "scene folder not found: " + base.string();
        return std::nullopt;
    }
    const fs::path full = fs::canonical(root / ref, ec);
    if (ec || !fs::is_regular_file(full)) {
        why = "file not found: " + reference;
        return std::nullopt;
    }
    // Symbolic links are resolved by canonical(): the result must still lie under the root.
    auto r = root.begin();
    auto f = full.begin();
    for (; r != root.end(); ++r, ++f) {
        if (f == full.end() || *r != *f) {
            why = "must not leave the scene folder (a link in '" + reference + "' leads outside)";
            return std::nullopt;
        }
    }
    return full;
}

}  // namespace mist
