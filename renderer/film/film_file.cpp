#include "renderer/film/film_file.h"

#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

namespace mist {
namespace {

constexpr char kMagic[8] = {'m', 'i', 's', 't', 'f', 'i', 'l', 'm'};
constexpr uint32_t kVersion = 1;

struct Header {
    char magic[8];
    uint32_t version;
    int32_t width, height;
    uint32_t aovs;
    uint32_t spp_done;
    uint32_t reserved;
};
static_assert(sizeof(Header) == 32);

}  // namespace

void save_film(const std::filesystem::path& path, const Film& film, uint32_t spp_done) {
    const std::filesystem::path tmp = path.parent_path() / (".tmp-" + path.filename().string());
    {
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        Header h{};
        std::memcpy(h.magic, kMagic, sizeof kMagic);
        h.version = kVersion;
        h.width = film.width();
        h.height = film.height();
        h.aovs = film.has_technique_aovs() ? 1 : 0;
        h.spp_done = spp_done;
        f.write(reinterpret_cast<const char*>(&h), sizeof h);
        const auto write_plane = [&](auto pixel) {
            for (int y = 0; y < film.height(); ++y)
                for (int x = 0; x < film.width(); ++x) {
                    const PixelStats& p = pixel(x, y);
                    f.write(reinterpret_cast<const char*>(&p), sizeof p);
                }
        };
        write_plane([&](int x, int y) -> const PixelStats& { return film.pixel(x, y); });
        if (film.has_technique_aovs()) {
            write_plane([&](int x, int y) -> const PixelStats& { return film.nee(x, y); });
            write_plane([&](int x, int y) -> const PixelStats& { return film.bsdf(x, y); });
        }
        f.flush();
        if (!f) throw std::runtime_error(tmp.string() + ": cannot write checkpoint");
    }
    std::filesystem::rename(tmp, path);
}

std::optional<FilmCheckpoint> load_film(const std::filesystem::path& path, int width, int height,
                                        bool technique_aovs) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return std::nullopt;
    Header h{};
    if (!f.read(reinterpret_cast<char*>(&h), sizeof h)) return std::nullopt;
    if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0 || h.version != kVersion ||
        h.width != width || h.height != height || h.aovs != (technique_aovs ? 1u : 0u))
        return std::nullopt;
    FilmCheckpoint c{Film(width, height, technique_aovs), h.spp_done};
    const auto read_plane = [&](auto pixel) {
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x)
                if (!f.read(reinterpret_cast<char*>(&pixel(x, y)), sizeof(PixelStats)))
                    return false;
        return true;
    };
    if (!read_plane([&](int x, int y) -> PixelStats& { return c.film.pixel(x, y); }))
        return std::nullopt;
    if (technique_aovs) {
        if (!read_plane([&](int x, int y) -> PixelStats& { return c.film.nee(x, y); }))
            return std::nullopt;
        if (!read_plane([&](int x, int y) -> PixelStats& { return c.film.bsdf(x, y); }))
            return std::nullopt;
    }
    // Every pixel of a completed pass has the same count, so the counts must agree with spp_done
    // (up to dropped invalid samples, which only lower them).
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            if (c.film.pixel(x, y).count > h.spp_done) return std::nullopt;
    return c;
}

}  // namespace mist
