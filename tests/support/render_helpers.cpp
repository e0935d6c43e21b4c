#include "tests/support/render_helpers.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "formats/cse168_format.h"
#include "formats/settings.h"
#include "renderer/film/image_io.h"
#include "renderer/progressive.h"

namespace mist::test {
namespace {

LoadedScene from_cse168(Cse168Scene parsed) {
    LoadedScene s;
    s.desc = std::move(parsed.scene);
    apply_settings(s.settings, parsed.settings);
    return s;
}

}  // namespace

LoadedScene load_test_file(const std::filesystem::path& path) {
    return from_cse168(read_cse168_file(path));
}

LoadedScene load_test_text(std::string_view text, const std::string& name) {
    return from_cse168(parse_cse168(text, name));
}

void scale_resolution(CameraDesc& camera, int width) {
    if (width <= 0) throw std::invalid_argument("scale_resolution: width must be positive");
    const double aspect = double(camera.height) / double(camera.width);
    camera.width = width;
    camera.height = std::max(1, int(std::lround(double(width) * aspect)));
}

void apply_overrides(LoadedScene& scene, const RenderOverrides& o) {
    if (o.width) scale_resolution(scene.desc.camera, *o.width);
    if (o.height) scene.desc.camera.height = *o.height;
    if (o.spp) scene.settings.spp = *o.spp;
    if (o.seed) scene.settings.seed = *o.seed;
    std::vector<SettingAssignment> assignments;
    for (const auto& [key, value] : o.settings)
        assignments.push_back({key, value, "test override"});
    apply_settings(scene.settings, assignments);
}

Film render(const Scene& scene, const RenderSettings& settings) {
    Film film(scene.camera.width, scene.camera.height, settings.technique_aovs);
    RenderBudget budget;
    budget.spp = uint32_t(settings.spp);
    const RenderResult r = render_progressive(scene, settings, film, budget);
    if (r.spp_done != budget.spp) throw std::runtime_error("render stopped early");
    return film;
}

Film render(const SceneDesc& desc, const RenderSettings& settings) {
    const std::unique_ptr<Scene> scene = build_scene(desc);
    return render(*scene, settings);
}

Film render_with(const Scene& scene, const LoadedScene& base, int spp, uint64_t seed,
                 const std::vector<std::pair<std::string, std::string>>& settings) {
    LoadedScene s = base;
    RenderOverrides o;
    o.spp = spp;
    o.seed = seed;
    o.settings = settings;
    apply_overrides(s, o);
    return render(scene, s.settings);
}

Image8 to_image8(const Film& film, float gamma) {
    Image8 img;
    img.width = film.width();
    img.height = film.height();
    img.rgb.resize(size_t(img.width) * size_t(img.height) * 3);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            for (int c = 0; c < 3; ++c)
                img.rgb[(size_t(y) * size_t(img.width) + size_t(x)) * 3 + size_t(c)] =
                    to_8bit(film.pixel(x, y).mean[c], gamma);
    return img;
}

Image8 read_image8(const std::filesystem::path& path) {
    const ImageData data = read_image(path);
    if (data.channels < 3) throw std::runtime_error(path.string() + ": expected an RGB image");
    Image8 img;
    img.width = data.width;
    img.height = data.height;
    img.rgb.resize(size_t(img.width) * size_t(img.height) * 3);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const float v = std::clamp(data.at(x, y, c), 0.0f, 1.0f);
                img.rgb[(size_t(y) * size_t(img.width) + size_t(x)) * 3 + size_t(c)] =
                    uint8_t(std::lround(v * 255.0f));
            }
    return img;
}

void write_image8(const std::filesystem::path& path, const Image8& img, int jpeg_quality) {
    OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT8);
    std::string ext = path.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    if (ext == ".jpg" || ext == ".jpeg") {
        spec.attribute("Compression", "jpeg:" + std::to_string(jpeg_quality));
        spec.attribute("jpeg:subsampling", "4:2:0");
    }
    auto out = OIIO::ImageOutput::create(path.string());
    if (!out)
        throw std::runtime_error(path.string() +
                                 ": cannot create image writer: " + OIIO::geterror());
    if (!out->open(path.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::UINT8, img.rgb.data()) || !out->close())
        throw std::runtime_error(path.string() + ": cannot write image: " + out->geterror());
}

Image8 jpeg_round_trip(const Image8& img, int quality, const std::filesystem::path& scratch) {
    write_image8(scratch, img, quality);
    return read_image8(scratch);
}

double seconds_since(const std::chrono::steady_clock::time_point& start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace mist::test
