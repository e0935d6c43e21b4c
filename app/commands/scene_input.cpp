#include "app/commands/scene_input.h"

namespace mist::cli {

ResolvedInput resolve_input(const SceneInput& in) {
    ResolvedInput out;
    out.loaded = load_scene_file(in.scene);
    std::vector<SettingAssignment> assignments = out.loaded.settings;
    if (!in.settings_file.empty()) {
        const auto from_file = load_settings_file(in.settings_file);
        assignments.insert(assignments.end(), from_file.begin(), from_file.end());
    }
    for (const std::string& a : in.assignments) {
        auto parsed = parse_assignment(a, "--set " + a);
        if (!parsed) throw InputError("--set " + a, "expected key=value");
        assignments.push_back(*parsed);
    }
    if (in.spp) assignments.push_back({"spp", std::to_string(*in.spp), "--spp"});
    if (in.seed) assignments.push_back({"seed", std::to_string(*in.seed), "--seed"});
    apply_settings(out.settings, assignments);
    return out;
}

}  // namespace mist::cli
