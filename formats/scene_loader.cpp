#include "formats/scene_loader.h"

#include <fstream>
#include <sstream>

#include "formats/cse168_format.h"
#include "formats/scene_json.h"

namespace mist {

LoadedScene load_scene_file(const std::filesystem::path& path) {
    const std::string ext = path.extension().string();
    if (ext == ".test") {
        Cse168Scene s = read_cse168_file(path);
        return {std::move(s.scene), std::move(s.settings)};
    }
    if (ext == ".json") {
        JsonScene s = read_scene_json_file(path);
        return {std::move(s.scene), std::move(s.settings)};
    }
    throw InputError(path.string(),
                     "unsupported scene format '" + ext + "' (expected .test or .json)");
}

std::vector<SettingAssignment> load_settings_file(const std::filesystem::path& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path.string(), "cannot read file");
    std::ostringstream ss;
    ss << f.rdbuf();
    const nlohmann::json doc = parse_json_text(ss.str(), path.string());
    const bool wrapped = doc.is_object() && doc.contains("settings");
    std::vector<Diagnostic> errors;
    auto out =
        settings_from_json(wrapped ? doc["settings"] : doc, wrapped ? "/settings" : "", errors);
    if (wrapped && doc.size() > 1)
        errors.push_back({"/", "a settings file holds only a settings object"});
    for (Diagnostic& d : errors) d.location = path.string() + ": " + d.location;
    if (!errors.empty()) throw InputError(std::move(errors));
    for (SettingAssignment& a : out) a.location = path.string() + ": " + a.location;
    return out;
}

}  // namespace mist
