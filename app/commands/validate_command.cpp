// `mist validate SCENE [--settings F] [--set k=v]...`: every check a render would make (format,
// references, settings, geometry), without rendering. Prints a one-line summary, exit 0; or the
// located errors, exit 2.
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app/commands/commands.h"
#include "app/commands/scene_input.h"
#include "renderer/scene/scene.h"

namespace mist::cli {
namespace {

int run_validate(const SceneInput& input) {
    const ResolvedInput in = resolve_input(input);
    const SceneDesc& s = in.loaded.scene;
    try {
        build_scene(s);  // the renderer's own consistency checks and the Embree build
    } catch (const std::invalid_argument& e) {
        throw InputError("", e.what());
    }
    size_t triangles = 0;
    for (const MeshDesc& m : s.meshes) triangles += m.triangles.size();
    const size_t lights =
        s.quad_lights.size() + s.point_lights.size() + s.directional_lights.size();
    std::printf(
        "%s: ok: %dx%d, %zu materials, %zu triangles, %zu spheres, %zu lights; %s, %d spp\n",
        input.scene.c_str(), s.camera.width, s.camera.height, s.materials.size(), triangles,
        s.spheres.size(), lights,
        settings_to_json(in.settings)["integrator"].get<std::string>().c_str(), in.settings.spp);
    return kOk;
}

}  // namespace

void add_validate_command(CLI::App& app, int& exit_code) {
    auto opt = std::make_shared<SceneInput>();
    CLI::App* cmd =
        app.add_subcommand("validate", "Check a scene and its settings without rendering");
    cmd->add_option("scene", opt->scene, "Scene file (.test or .json)")->required();
    cmd->add_option("--settings", opt->settings_file, "JSON settings file");
    cmd->add_option("--set", opt->assignments, "Override a setting: key=value (repeatable)");
    cmd->callback(
        [opt, &exit_code] { exit_code = run_guarded([&] { return run_validate(*opt); }); });
}

}  // namespace mist::cli
