#include "api/scene_loader.h"

#include "api/cse168_format.h"

namespace mist {

LoadedScene load_scene_file(const std::filesystem::path& path) {
    const std::string ext = path.extension().string();
    if (ext == ".test") {
        Cse168Scene s = read_cse168_file(path);
        return {std::move(s.scene), std::move(s.settings)};
    }
    throw InputError(path.string(), "unsupported scene format '" + ext + "' (expected .test)");
}

}  // namespace mist
