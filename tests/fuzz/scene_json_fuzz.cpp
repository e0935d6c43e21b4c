// libFuzzer target: mist's JSON scene reader and the JSON settings reader (formats/scene_json.h,
// formats/settings.h, and load_settings_file's document shapes) on arbitrary bytes. OBJ references
// resolve in the shipped scenes/ folder. An accepted scene must be renderable (fuzz_oracles.h)
// and survive a write + read (scene_to_json) unchanged.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "formats/scene_json.h"
#include "tests/formats/scene_json_compare.h"
#include "tests/fuzz/fuzz_oracles.h"

namespace {

void check_settings_document(const nlohmann::json& doc) {
    using namespace mist;
    // The two shapes load_settings_file reads: {"spp": 4} or {"settings": {"spp": 4}}.
    const bool wrapped = doc.is_object() && doc.contains("settings");
    std::vector<Diagnostic> errors;
    const auto assignments =
        settings_from_json(wrapped ? doc["settings"] : doc, wrapped ? "/settings" : "", errors);
    if (!errors.empty()) return fuzz::check_located(InputError(std::move(errors)), {"/"});
    RenderSettings s;
    try {
        apply_settings(s, assignments);
    } catch (const InputError& e) {
        fuzz::fail("settings_from_json accepted settings that do not apply: " +
                   std::string(e.what()));
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace mist;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    nlohmann::json doc;
    try {
        doc = parse_json_text(text, "fuzz.json");
    } catch (const InputError& e) {
        fuzz::check_located(e, {"fuzz.json"});
        return 0;
    }
    check_settings_document(doc);

    const SceneJsonOptions options{MIST_SOURCE_DIR "/scenes", "fuzz.json"};
    JsonScene parsed;
    try {
        parsed = parse_scene_json(doc, options);
    } catch (const InputError& e) {
        fuzz::check_located(e, {"/"});
        return 0;
    }
    fuzz::check_scene(parsed.scene);
    RenderSettings settings;
    try {
        apply_settings(settings, parsed.settings);
    } catch (const InputError& e) {
        fuzz::fail("the reader accepted settings that do not apply: " + std::string(e.what()));
    }

    std::string written;
    try {
        written = scene_to_json(parsed.scene, &settings).dump();
    } catch (const nlohmann::json::exception& e) {
        fuzz::fail("scene_to_json failed on an accepted scene: " + std::string(e.what()));
    }
    try {
        const JsonScene back = parse_scene_json_text(written, options);
        const auto diffs = test::scene_differences(parsed.scene, back.scene);
        MIST_FUZZ_EXPECT(diffs.empty(), test::join_differences(diffs));
    } catch (const InputError& e) {
        fuzz::fail("the written scene does not load: " + std::string(e.what()));
    }
    return 0;
}
