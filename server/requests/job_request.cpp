#include "server/requests/job_request.h"

#include "formats/cse168_format.h"
#include "formats/json_reader.h"
#include "formats/settings.h"

namespace mist {
namespace {

using nlohmann::json;

/// Re-roots diagnostics of a sub-document under `prefix` ("/scene").
void prefix_diagnostics(const InputError& e, const std::string& prefix,
                        std::vector<Diagnostic>& out) {
    for (const Diagnostic& d : e.diagnostics()) {
        const bool pointer = !d.location.empty() && d.location[0] == '/';
        out.push_back({pointer ? prefix + (d.location == "/" ? "" : d.location) : prefix,
                       pointer || d.location.empty() ? d.message : d.location + ": " + d.message});
    }
}

/// .test diagnostics are "scene_text:12"; the body pointer is /scene_text, the line goes in the
/// message.
void cse168_diagnostics(const InputError& e, std::vector<Diagnostic>& out) {
    for (const Diagnostic& d : e.diagnostics()) {
        std::string msg = d.message;
        const auto colon = d.location.rfind(':');
        if (colon != std::string::npos && colon + 1 < d.location.size())
            msg = "line " + d.location.substr(colon + 1) + ": " + msg;
        out.push_back({"/scene_text", msg});
    }
}

}  // namespace

void check_job_limits(const SceneDesc& scene, const RenderSettings& s, const JobLimits& limits,
                      std::vector<Diagnostic>& errors) {
    const CameraDesc& c = scene.camera;
    if (c.width > limits.max_dimension || c.height > limits.max_dimension ||
        (long long)c.width * c.height > limits.max_pixels) {
        errors.push_back(
            {"/scene/camera", "image " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                                  " exceeds this server's limit (" +
                                  std::to_string(limits.max_dimension) + " per side, " +
                                  std::to_string(limits.max_pixels) + " pixels)"});
    }
    if (s.spp > limits.max_spp)
        errors.push_back(
            {"/settings/spp", "exceeds this server's limit of " + std::to_string(limits.max_spp)});
    if (s.max_depth > limits.max_depth)
        errors.push_back({"/settings/max_depth",
                          "exceeds this server's limit of " + std::to_string(limits.max_depth)});
    size_t triangles = 0;
    for (const MeshDesc& m : scene.meshes) triangles += m.triangles.size();
    if (triangles > limits.max_triangles)
        errors.push_back({"/scene", std::to_string(triangles) +
                                        " triangles exceed this server's limit of " +
                                        std::to_string(limits.max_triangles)});
}

namespace {

bool references_files(const json& scene) {
    for (const json& o : scene.value("objects", json::array()))
        if (o.is_object() && o.contains("file")) return true;
    return false;
}

}  // namespace

RequestScene parse_request_scene(const json& body, const SceneJsonOptions& options,
                                 std::vector<Diagnostic>& errors) {
    JsonReader r(errors);
    RequestScene out;
    const bool has_scene = body.contains("scene"), has_text = body.contains("scene_text");
    if (has_scene == has_text) {
        r.error("/scene",
                "give exactly one of scene (a mist JSON scene) or scene_text (with scene_format)");
    } else if (has_scene) {
        if (body.contains("scene_format")) r.error("/scene_format", "only applies to scene_text");
        try {
            JsonScene s = parse_scene_json(body["scene"], options);
            out.desc = std::move(s.scene);
            out.settings = std::move(s.settings);
            out.scene = body["scene"];
            out.scene.erase("settings");  // folded into the request's settings
            // A job carries everything a worker needs, wherever it runs: meshes read from
            // files (OBJ) are written into the stored scene, as mist convert writes them.
            if (references_files(out.scene)) out.scene = scene_to_json(out.desc);
        } catch (const InputError& e) {
            prefix_diagnostics(e, "/scene", errors);
        }
    } else {
        const auto format = r.string(body, "", "scene_format", true);
        const auto text = r.string(body, "", "scene_text", true);
        if (format && *format != "cse168")
            r.error("/scene_format", "must be \"cse168\" (or send a mist JSON scene as \"scene\")");
        if (format && text && *format == "cse168") {
            try {
                Cse168Scene s = parse_cse168(*text, "scene_text");
                out.desc = std::move(s.scene);
                out.settings = std::move(s.settings);
                out.scene = scene_to_json(out.desc);
            } catch (const InputError& e) {
                cse168_diagnostics(e, errors);
            }
        }
    }
    return out;
}

json JobRequest::to_spec() const {
    json outputs = json::array();
    if (write_exr) outputs.push_back("exr");
    if (write_png) outputs.push_back("png");
    return {{"scene", scene},
            {"settings", settings_to_json(settings)},
            {"priority", priority},
            {"name", name},
            {"outputs", outputs}};
}

JobRequest parse_job_request(const json& body, const SceneJsonOptions& options,
                             const JobLimits& limits) {
    std::vector<Diagnostic> errors;
    JsonReader r(errors);
    JobRequest req;
    if (!r.check_object(
            body, "",
            {"scene", "scene_text", "scene_format", "settings", "priority", "name", "outputs"}))
        throw InputError(std::move(errors));

    RequestScene scene = parse_request_scene(body, options, errors);
    req.desc = std::move(scene.desc);
    req.scene = std::move(scene.scene);
    std::vector<SettingAssignment> scene_settings = std::move(scene.settings);

    std::vector<SettingAssignment> overrides;
    if (body.contains("settings"))
        overrides = settings_from_json(body["settings"], "/settings", errors);
    if (auto p = r.integer(body, "", "priority", -1000, 1000)) req.priority = int(*p);
    if (auto n = r.string(body, "", "name")) {
        if (n->size() > 200) r.error("/name", "must be at most 200 characters");
        req.name = *n;
    }
    if (body.contains("outputs")) {
        const json& o = body["outputs"];
        req.write_exr = req.write_png = false;
        if (!o.is_array() || o.empty()) {
            r.error("/outputs", "must be a non-empty array of \"exr\" and/or \"png\"");
        } else {
            for (size_t i = 0; i < o.size(); ++i) {
                if (o[i] == "exr")
                    req.write_exr = true;
                else if (o[i] == "png")
                    req.write_png = true;
                else
                    r.error(JsonReader::child("/outputs", i),
                            "must be \"exr\" or \"png\", got " + o[i].dump());
            }
        }
    }
    if (errors.empty()) {
        scene_settings.insert(scene_settings.end(), overrides.begin(), overrides.end());
        try {
            apply_settings(req.settings, scene_settings);
        } catch (const InputError& e) {
            prefix_diagnostics(e, "/scene", errors);
        }
        check_job_limits(req.desc, req.settings, limits, errors);
    }
    if (!errors.empty()) throw InputError(std::move(errors));
    return req;
}

JobRequest job_request_from_spec(const json& spec, const SceneJsonOptions& options) {
    JobRequest req;
    JsonScene s = parse_scene_json(spec.at("scene"), options);
    req.desc = std::move(s.scene);
    req.scene = spec.at("scene");
    std::vector<Diagnostic> errors;
    const auto assignments = settings_from_json(spec.at("settings"), "/settings", errors);
    if (!errors.empty()) throw InputError(std::move(errors));
    apply_settings(req.settings, assignments);
    req.priority = spec.value("priority", 0);
    req.name = spec.value("name", "");
    req.write_exr = req.write_png = false;
    for (const auto& o : spec.value("outputs", json::array({"exr", "png"}))) {
        req.write_exr = req.write_exr || o == "exr";
        req.write_png = req.write_png || o == "png";
    }
    return req;
}

}  // namespace mist
