// libFuzzer target: the CSE 168 `.test` reader (formats/cse168_format.h) on arbitrary bytes. An
// accepted file must give a renderable scene (fuzz_oracles.h), settings that apply, and survive
// `mist convert`: scene_to_json read back by the JSON reader gives the same scene.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "formats/cse168_format.h"
#include "formats/scene_json.h"
#include "tests/formats/scene_json_compare.h"
#include "tests/fuzz/fuzz_oracles.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace mist;
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    Cse168Scene parsed;
    try {
        parsed = parse_cse168(text, "fuzz.test");
    } catch (const InputError& e) {
        fuzz::check_located(e, {"fuzz.test"});
        return 0;
    }
    fuzz::check_scene(parsed.scene);

    RenderSettings settings;
    try {
        apply_settings(settings, parsed.settings);
    } catch (const InputError& e) {
        fuzz::fail("the reader accepted settings that do not apply: " + std::string(e.what()));
    }

    // `mist convert`: the JSON document must read back to the same scene and settings.
    std::string json_text;
    try {
        json_text = scene_to_json(parsed.scene, &settings).dump();
    } catch (const nlohmann::json::exception& e) {
        fuzz::fail("scene_to_json failed on an accepted scene: " + std::string(e.what()));
    }
    try {
        const JsonScene back = parse_scene_json_text(json_text, {".", "converted.json"});
        const auto diffs = test::scene_differences(parsed.scene, back.scene);
        MIST_FUZZ_EXPECT(diffs.empty(), test::join_differences(diffs));
        RenderSettings back_settings;
        apply_settings(back_settings, back.settings);
        MIST_FUZZ_EXPECT(settings_to_json(back_settings) == settings_to_json(settings),
                         "settings changed in the round trip");
    } catch (const InputError& e) {
        fuzz::fail("the converted scene does not load: " + std::string(e.what()));
    }
    return 0;
}
