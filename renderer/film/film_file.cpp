#include "renderer/film/film_file.h"

#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace mist {
namespace {

constexpr char kMagic[8] = {'m', 'i', 's', 't', 'f', 'i', 'l', 'm'};
constexpr uint32_t kVersion = 2;

struct Header {
    char magic[8];
    uint32_t version;
    int32_t image_width, image_height;
    int32_t x0, y0, width, height;
    uint32_t aovs;
    uint32_t spp_done;
    uint32_t reserved;
};
static_assert(sizeof(Header) == 48);
static_assert(sizeof(PixelStats) == 28, "the file stores PixelStats as they lie in memory");

[[noreturn]] void reject(const std::string& why) {
    throw std::runtime_error("film bytes: " + why);
}

}  // namespace

std::string encode_film(const Film& film, uint32_t spp_done, int image_width, int image_height) {
    const PixelRect window = film.window();
    if (window.empty() || !PixelRect{0, 0, image_width, image_height}.contains(window))
        throw std::invalid_argument("encode_film: the film's window does not lie inside the " +
                                    std::to_string(image_width) + " x " +
                                    std::to_string(image_height) + " image");
    Header h{};
    std::memcpy(h.magic, kMagic, sizeof kMagic);
    h.version = kVersion;
    h.image_width = image_width, h.image_height = image_height;
    h.x0 = window.x0, h.y0 = window.y0, h.width = window.width(), h.height = window.height();
    h.aovs = film.has_technique_aovs() ? 1 : 0;
    h.spp_done = spp_done;
    const size_t planes = film.has_technique_aovs() ? 3 : 1;
    std::string bytes;
    bytes.reserve(sizeof h + planes * window.pixel_count() * sizeof(PixelStats));
    bytes.append(reinterpret_cast<const char*>(&h), sizeof h);
    const auto write_plane = [&](auto pixel) {
        for (int y = window.y0; y < window.y1; ++y)
            for (int x = window.x0; x < window.x1; ++x)
                bytes.append(reinterpret_cast<const char*>(&pixel(x, y)), sizeof(PixelStats));
    };
    write_plane([&](int x, int y) -> const PixelStats& { return film.pixel(x, y); });
    if (film.has_technique_aovs()) {
        write_plane([&](int x, int y) -> const PixelStats& { return film.nee(x, y); });
        write_plane([&](int x, int y) -> const PixelStats& { return film.bsdf(x, y); });
    }
    return bytes;
}

FilmCheckpoint decode_film(std::string_view bytes) {
    Header h{};
    if (bytes.size() < sizeof h)
        reject("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the " +
               std::to_string(sizeof h) + "-byte header");
    std::memcpy(&h, bytes.data(), sizeof h);
    if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0) reject("not a mist film (bad magic)");
    if (h.version != kVersion)
        reject("format version " + std::to_string(h.version) + ", this build reads version " +
               std::to_string(kVersion));
    const int64_t x1 = int64_t(h.x0) + h.width, y1 = int64_t(h.y0) + h.height;
    if (h.image_width <= 0 || h.image_height <= 0 || h.width <= 0 || h.height <= 0 || h.x0 < 0 ||
        h.y0 < 0 || x1 > h.image_width || y1 > h.image_height)
        reject("inconsistent sizes: window " + std::to_string(h.width) + " x " +
               std::to_string(h.height) + " at (" + std::to_string(h.x0) + ", " +
               std::to_string(h.y0) + ") does not lie inside the " + std::to_string(h.image_width) +
               " x " + std::to_string(h.image_height) + " image");
    if (h.aovs > 1) reject("inconsistent header: AOV flag " + std::to_string(h.aovs));
    const PixelRect window{h.x0, h.y0, int(x1), int(y1)};
    // Compared by division first: the product of a lying header's sizes may not fit in 64 bits.
    const size_t plane_bytes = (h.aovs ? 3 : 1) * sizeof(PixelStats);
    const size_t body = bytes.size() - sizeof h;
    if (window.pixel_count() > body / plane_bytes || window.pixel_count() * plane_bytes > body)
        reject("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the " +
               std::to_string(window.width()) + " x " + std::to_string(window.height()) +
               " window the header gives");
    if (window.pixel_count() * plane_bytes < body)
        reject("inconsistent sizes: " + std::to_string(body - window.pixel_count() * plane_bytes) +
               " bytes after the header's " + std::to_string(window.width()) + " x " +
               std::to_string(window.height()) + " window");
    FilmCheckpoint c{Film(window, h.aovs != 0), h.spp_done, h.image_width, h.image_height};
    const char* at = bytes.data() + sizeof h;
    const auto read_plane = [&](auto pixel) {
        for (int y = window.y0; y < window.y1; ++y)
            for (int x = window.x0; x < window.x1; ++x, at += sizeof(PixelStats))
                std::memcpy(&pixel(x, y), at, sizeof(PixelStats));
    };
    read_plane([&](int x, int y) -> PixelStats& { return c.film.pixel(x, y); });
    if (h.aovs) {
        read_plane([&](int x, int y) -> PixelStats& { return c.film.nee(x, y); });
        read_plane([&](int x, int y) -> PixelStats& { return c.film.bsdf(x, y); });
    }
    // spp_done bounds every pixel's count (dropped invalid samples and adaptive sampling only
    // lower counts), so a larger one means the bytes are not what the header says.
    for (int y = window.y0; y < window.y1; ++y)
        for (int x = window.x0; x < window.x1; ++x)
            if (c.film.pixel(x, y).count > h.spp_done)
                reject("pixel (" + std::to_string(x) + ", " + std::to_string(y) + ") has " +
                       std::to_string(c.film.pixel(x, y).count) + " samples, more than spp_done " +
                       std::to_string(h.spp_done));
    return c;
}

void save_film(const std::filesystem::path& path, const Film& film, uint32_t spp_done) {
    if (film.x0() != 0 || film.y0() != 0)
        throw std::invalid_argument("save_film: a window film (use encode_film)");
    const std::string bytes = encode_film(film, spp_done, film.width(), film.height());
    const std::filesystem::path tmp = path.parent_path() / (".tmp-" + path.filename().string());
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        f.write(bytes.data(), std::streamsize(bytes.size()));
        f.flush();
        if (!f) throw std::runtime_error(tmp.string() + ": cannot write checkpoint");
    }
    std::filesystem::rename(tmp, path);
}

std::optional<FilmCheckpoint> load_film(const std::filesystem::path& path, int width, int height,
                                        bool technique_aovs) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return std::nullopt;
    const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (f.bad()) return std::nullopt;
    std::optional<FilmCheckpoint> c;
    try {
        c = decode_film(bytes);
    } catch (const std::runtime_error&) {
        return std::nullopt;
    }
    if (c->image_width != width || c->image_height != height ||
        c->film.window() != PixelRect{0, 0, width, height} ||
        c->film.has_technique_aovs() != technique_aovs)
        return std::nullopt;
    return c;
}

}  // namespace mist
