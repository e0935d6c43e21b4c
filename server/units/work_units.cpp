#include "server/units/work_units.h"

#include <algorithm>
#include <stdexcept>

namespace mist::server {

std::vector<WorkUnit> plan_units(int width, int height, uint32_t spp, bool adaptive,
                                 const UnitSizing& sizing) {
    if (width <= 0 || height <= 0 || spp == 0) throw std::invalid_argument("plan_units: empty");
    const int tile = std::max(16, sizing.tile / 16 * 16);
    const int64_t tile_pixels = int64_t(std::min(tile, width)) * int64_t(std::min(tile, height));
    const int64_t tiles = int64_t((width + tile - 1) / tile) * int64_t((height + tile - 1) / tile);
    // Every range but the last has the same length, so a pixel's ranges are the same for every
    // tile and the merge order per pixel is sample order.
    uint32_t range = spp;
    if (!adaptive) {
        const int64_t per_tile = std::max<int64_t>(1, sizing.target_samples / tile_pixels);
        int64_t ranges = (int64_t(spp) + per_tile - 1) / per_tile;
        // A job of few tiles still comes in min_units pieces: progress and previews while it
        // renders, and work for more than one worker.
        ranges = std::max(ranges, (int64_t(sizing.min_units) + tiles - 1) / tiles);
        ranges = std::clamp<int64_t>(ranges, 1, spp);
        range = uint32_t((int64_t(spp) + ranges - 1) / ranges);
    }
    std::vector<WorkUnit> units;
    for (uint32_t s0 = 0; s0 < spp; s0 += range) {
        for (int y = 0; y < height; y += tile) {
            for (int x = 0; x < width; x += tile) {
                WorkUnit u;
                u.index = int(units.size());
                u.x0 = x, u.y0 = y;
                u.x1 = std::min(x + tile, width), u.y1 = std::min(y + tile, height);
                u.first_sample = s0;
                u.end_sample = std::min(spp, s0 + range);
                units.push_back(u);
            }
        }
    }
    return units;
}

nlohmann::json to_json(const WorkUnit& u) {
    return {{"index", u.index},
            {"rect", {u.x0, u.y0, u.x1, u.y1}},
            {"samples", {u.first_sample, u.end_sample}}};
}

WorkUnit work_unit_from_json(const nlohmann::json& j) {
    try {
        WorkUnit u;
        u.index = j.at("index").get<int>();
        const auto& r = j.at("rect");
        u.x0 = r.at(0).get<int>(), u.y0 = r.at(1).get<int>();
        u.x1 = r.at(2).get<int>(), u.y1 = r.at(3).get<int>();
        const auto& s = j.at("samples");
        u.first_sample = s.at(0).get<uint32_t>(), u.end_sample = s.at(1).get<uint32_t>();
        if (u.x1 <= u.x0 || u.y1 <= u.y0 || u.end_sample <= u.first_sample)
            throw std::runtime_error("empty");
        return u;
    } catch (const std::exception& e) {
        throw std::runtime_error("not a work unit (" + std::string(e.what()) + "): " + j.dump());
    }
}

}  // namespace mist::server
