#include "renderer/film/image_io.h"

#include <OpenImageIO/imageio.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace mist {
namespace {

std::string lower_extension(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

void write_pixels(const std::filesystem::path& path, const OIIO::ImageSpec& spec,
                  const void* data) {
    auto out = OIIO::ImageOutput::create(path.string());
    if (!out)
        throw std::runtime_error(path.string() +
                                 ": cannot create image writer: " + OIIO::geterror());
    // OpenImageIO's messages do not say why a write failed ("File output failed"); the system
    // call that failed left its reason in errno (ENOSPC, EROFS, EIO...), so report that too.
    errno = 0;
    if (!out->open(path.string(), spec) || !out->write_image(spec.format, data) || !out->close()) {
        const int err = errno;
        std::string message = path.string() + ": cannot write image: " + out->geterror();
        if (err != 0) message += std::string(" (") + std::strerror(err) + ")";
        throw std::runtime_error(message);
    }
}

void write_exr(const std::filesystem::path& path, const Film& film) {
    std::vector<std::string> names = {"R",          "G",          "B",      "variance.R",
                                      "variance.G", "variance.B", "samples"};
    if (film.has_technique_aovs()) {
        for (const char* n : {"nee.R", "nee.G", "nee.B", "bsdf.R", "bsdf.G", "bsdf.B"})
            names.push_back(n);
    }
    const int nc = int(names.size());
    OIIO::ImageSpec spec(film.width(), film.height(), nc, OIIO::TypeDesc::FLOAT);
    spec.channelnames = names;
    spec.alpha_channel = -1;
    spec.attribute("compression", "zip");
    std::vector<float> data(size_t(film.width()) * film.height() * nc);
    for (int y = 0; y < film.height(); ++y) {
        for (int x = 0; x < film.width(); ++x) {
            float* px = &data[(size_t(y) * film.width() + x) * nc];
            const int fx = film.x0() + x, fy = film.y0() + y;
            const PixelStats& p = film.pixel(fx, fy);
            const Rgb var = p.variance_of_mean();
            for (int c = 0; c < 3; ++c) px[c] = p.mean[c], px[3 + c] = var[c];
            px[6] = float(p.count);
            if (film.has_technique_aovs()) {
                for (int c = 0; c < 3; ++c) {
                    px[7 + c] = film.nee(fx, fy).mean[c];
                    px[10 + c] = film.bsdf(fx, fy).mean[c];
                }
            }
        }
    }
    write_pixels(path, spec, data.data());
}

void write_png(const std::filesystem::path& path, const Film& film, float gamma) {
    OIIO::ImageSpec spec(film.width(), film.height(), 3, OIIO::TypeDesc::UINT8);
    std::vector<unsigned char> data(size_t(film.width()) * film.height() * 3);
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x)
            for (int c = 0; c < 3; ++c)
                data[(size_t(y) * film.width() + x) * 3 + c] =
                    to_8bit(film.pixel(film.x0() + x, film.y0() + y).mean[c], gamma);
    write_pixels(path, spec, data.data());
}

}  // namespace

void write_image(const std::filesystem::path& path, const Film& film, float gamma) {
    const std::string ext = lower_extension(path);
    if (ext == ".exr") return write_exr(path, film);
    if (ext == ".png") return write_png(path, film, gamma);
    throw std::runtime_error(path.string() + ": unsupported image format '" + ext +
                             "' (use .exr or .png)");
}

int ImageData::channel_index(const std::string& name) const {
    for (size_t i = 0; i < channel_names.size(); ++i)
        if (channel_names[i] == name) return int(i);
    return -1;
}

ImageData read_image(const std::filesystem::path& path) {
    auto in = OIIO::ImageInput::open(path.string());
    if (!in) throw std::runtime_error(path.string() + ": cannot read image: " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    ImageData img;
    img.width = spec.width;
    img.height = spec.height;
    img.channels = spec.nchannels;
    img.channel_names = spec.channelnames;
    img.pixels.resize(size_t(img.width) * img.height * img.channels);
    if (!in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.pixels.data()))
        throw std::runtime_error(path.string() + ": cannot decode image: " + in->geterror());
    in->close();
    return img;
}

}  // namespace mist
