#pragma once
// A job's work units: a rectangle of the image times a range of sample indices. A unit's
// samples are fixed by the seed, the pixel and the sample index, so whoever renders it makes
// the same film; the job's film is the units' films merged in unit order, which makes the image
// the same whatever the number of workers, their threads, the order units finish in and the
// retries. Units are numbered sample range first (every tile of range 0, then range 1, ...), so
// that each pixel's ranges merge in sample order and a prefix of the units is a whole image.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

namespace mist::server {

struct WorkUnit {
    int index = 0;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< pixels [x0, x1) x [y0, y1)
    uint32_t first_sample = 0;           ///< samples [first_sample, end_sample) of each pixel
    uint32_t end_sample = 0;

    int64_t pixels() const { return int64_t(x1 - x0) * int64_t(y1 - y0); }
    /// Camera samples the unit takes (an upper bound under adaptive sampling).
    int64_t samples() const { return pixels() * int64_t(end_sample - first_sample); }
};

/// How large units are. A unit should be seconds of work: long enough that claiming and
/// committing it (two short transactions, 4 ms together) is a small share of its time, short
/// enough that a lost unit costs little and a few workers share even a small job. The default
/// tile is 64 px (a multiple of the renderer's 16 px tiles, so a tile's pixels render exactly
/// as in a whole image) and a unit takes about 2^22 camera samples: 1.5 s on one core for the
/// Cornell box at depth 5, of which claim and commit take 0.6 % (bench/farm/results.json).
struct UnitSizing {
    int tile = 64;
    int64_t target_samples = int64_t(1) << 22;
    int min_units = 8;  ///< a small job's samples are split until it has this many units
};

/// Splits a width x height image at `spp` samples per pixel into units. Adaptive sampling
/// decides between passes from a pixel's 3x3 neighbourhood, so its units are whole sample
/// ranges: one per tile, each tile deciding from its own pixels.
std::vector<WorkUnit> plan_units(int width, int height, uint32_t spp, bool adaptive,
                                 const UnitSizing& sizing = {});

nlohmann::json to_json(const WorkUnit& u);
/// Throws std::runtime_error when `j` is not a unit (a store written by something else).
WorkUnit work_unit_from_json(const nlohmann::json& j);

}  // namespace mist::server
