#pragma once
// Comparison checkpoints: every stage of a comparison (the rendered reference, then each
// strategy) keeps its film and its running numbers in a checkpoint folder, so that a comparison
// interrupted by a shutdown or a crash goes on from the passes it had completed, as a render job
// does (server/jobs/job_service.cpp), instead of from the start. A stage's files:
//   stage-<i>.film  the film (renderer/film/film_file.h), with its spp
//   stage-<i>.json  {"name", "spp_done", "seconds", "samples", "rays", "invalid", "next_spp",
//                    "convergence", "converged", "complete"}, written after the film
// A stage whose JSON and film disagree (a crash between the two writes), or that belongs to
// another stage name, is not resumed: it renders again from its start.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "compare/comparison.h"

namespace mist {

/// A stage's numbers so far (its film is kept beside them).
struct StageState {
    std::string name;       ///< "reference" or the strategy's name
    RenderResult render;    ///< spp_done, seconds and stats of the stage so far
    uint32_t next_spp = 1;  ///< strategies: the end of the convergence segment in progress
    std::vector<Checkpoint> convergence;
    bool complete = false;
};

struct StageCheckpoint {
    StageState state;
    Film film;
};

/// Writes stage `index` (film first, then the JSON, each through a rename). Throws
/// std::runtime_error when a file cannot be written.
void save_stage_checkpoint(const std::filesystem::path& dir, int index, const StageState& s,
                           const Film& film);

/// Stage `index` if its files exist, agree, are of stage `name` and of a width x height film.
std::optional<StageCheckpoint> load_stage_checkpoint(const std::filesystem::path& dir, int index,
                                                     const std::string& name, int width,
                                                     int height);

}  // namespace mist
