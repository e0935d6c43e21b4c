#include "compare/comparison_reference.h"

#include <stdexcept>
#include <string>

#include "formats/diagnostics.h"
#include "renderer/film/image_io.h"

namespace mist {

Film read_reference_exr(const std::filesystem::path& path, int width, int height) {
    const std::string where = "--reference " + path.string();
    ImageData img;
    try {
        img = read_image(path);
    } catch (const std::exception& e) {
        // read_image's message starts with the path, which `where` names already.
        std::string message = e.what();
        const std::string prefix = path.string() + ": ";
        if (message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
        throw InputError(where, message);
    }
    const int r = img.channel_index("R"), g = img.channel_index("G"), b = img.channel_index("B");
    if (r < 0 || g < 0 || b < 0) throw InputError(where, "the reference has no R, G, B channels");
    if (img.width != width || img.height != height)
        throw InputError(where, "the reference is " + std::to_string(img.width) + "x" +
                                    std::to_string(img.height) + ", the scene renders " +
                                    std::to_string(width) + "x" + std::to_string(height));
    const int vr = img.channel_index("variance.R"), vg = img.channel_index("variance.G"),
              vb = img.channel_index("variance.B"), ns = img.channel_index("samples");
    const bool has_var = vr >= 0 && vg >= 0 && vb >= 0;
    Film film(width, height, false);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            PixelStats& p = film.pixel(x, y);
            p.mean = {img.at(x, y, r), img.at(x, y, g), img.at(x, y, b)};
            if (!has_var) {
                p.count = 1;
                continue;
            }
            const float samples = ns >= 0 ? img.at(x, y, ns) : 0.0f;
            p.count = samples >= 2 ? uint32_t(samples) : 2u;
            const float k = float(p.count) * float(p.count - 1);
            p.m2 = {img.at(x, y, vr) * k, img.at(x, y, vg) * k, img.at(x, y, vb) * k};
        }
    }
    return film;
}

}  // namespace mist
