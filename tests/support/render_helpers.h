#pragma once
// Rendering for the image tests: read a course `.test` scene (file or text) into a SceneDesc and
// RenderSettings, override what a test needs (a smaller film, spp, seed, any setting key), render
// it with the real tile loop (build_scene + render_progressive) and tone-map a film to the 8-bit
// values the PNG writer stores.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "renderer/film/film.h"
#include "renderer/render_settings.h"
#include "renderer/scene/scene.h"
#include "renderer/scene/scene_desc.h"

namespace mist::test {

/// A course scene ready to render: the description and the settings its file gives (course
/// defaults for everything it leaves out).
struct LoadedScene {
    SceneDesc desc;
    RenderSettings settings;
};

/// Reads a `.test` file; throws InputError on a bad file.
LoadedScene load_test_file(const std::filesystem::path& path);
/// Parses `.test` text (`name` appears in error locations only).
LoadedScene load_test_text(std::string_view text, const std::string& name = "inline.test");

/// What a test changes before rendering. Unset fields keep the scene's own values.
struct RenderOverrides {
    std::optional<int> width;   ///< film width; the height follows the aspect ratio (rounded)
    std::optional<int> height;  ///< explicit height (with or without width)
    std::optional<int> spp;
    std::optional<uint64_t> seed;
    /// Any other setting by its key, as `mist render --set key=value` takes it.
    std::vector<std::pair<std::string, std::string>> settings;
};

/// Applies `o` to `scene` in place; throws InputError for a bad setting.
void apply_overrides(LoadedScene& scene, const RenderOverrides& o);

/// Film width `width`, height scaled to keep the aspect ratio (at least 1 pixel). The camera's
/// vertical field of view is kept, so the same view is rendered with fewer pixels.
void scale_resolution(CameraDesc& camera, int width);

/// Renders `settings.spp` samples per pixel of an already built scene into a fresh film, using
/// the calling thread's TBB arena.
Film render(const Scene& scene, const RenderSettings& settings);
/// Builds the scene and renders it.
Film render(const SceneDesc& desc, const RenderSettings& settings);
/// Renders `scene` (built from `base`) with `base`'s settings, `spp` samples per pixel, `seed`
/// and `settings` on top (keys and values as `mist render --set` takes them).
Film render_with(const Scene& scene, const LoadedScene& base, int spp, uint64_t seed,
                 const std::vector<std::pair<std::string, std::string>>& settings);
inline Film render(const LoadedScene& s) {
    return render(s.desc, s.settings);
}

/// The film as the PNG writer stores it: interleaved RGB, to_8bit(mean, gamma) per channel.
struct Image8 {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;  ///< 3 per pixel, row 0 at the top

    uint8_t at(int x, int y, int c) const {
        return rgb[(size_t(y) * size_t(width) + size_t(x)) * 3 + size_t(c)];
    }
};
Image8 to_image8(const Film& film, float gamma);
/// Reads an 8-bit RGB image (PNG or JPEG) exactly: OIIO's [0,1] floats back to 0..255.
Image8 read_image8(const std::filesystem::path& path);

/// Writes an 8-bit image; the format follows the extension (.png, .jpg: OIIO). For JPEG,
/// `jpeg_quality` is the IJG quality and chroma is subsampled 4:2:0 (libjpeg's default).
void write_image8(const std::filesystem::path& path, const Image8& img, int jpeg_quality = 85);
/// `img` encoded as a 4:2:0 JPEG of IJG quality `quality` and decoded again, through the file
/// `scratch` (overwritten): what saving a render as the course's references were saved does.
Image8 jpeg_round_trip(const Image8& img, int quality, const std::filesystem::path& scratch);

/// Seconds since `start` (steady clock), for the runtimes the tests print.
double seconds_since(const std::chrono::steady_clock::time_point& start);

}  // namespace mist::test
