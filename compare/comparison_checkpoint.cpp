#include "compare/comparison_checkpoint.h"

#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "renderer/film/film_file.h"

namespace mist {
namespace {

std::filesystem::path film_path(const std::filesystem::path& dir, int index) {
    return dir / ("stage-" + std::to_string(index) + ".film");
}

std::filesystem::path json_path(const std::filesystem::path& dir, int index) {
    return dir / ("stage-" + std::to_string(index) + ".json");
}

}  // namespace

void save_stage_checkpoint(const std::filesystem::path& dir, int index, const StageState& s,
                           const Film& film) {
    std::filesystem::create_directories(dir);
    save_film(film_path(dir, index), film, s.render.spp_done);
    nlohmann::json convergence = nlohmann::json::array();
    for (const Checkpoint& c : s.convergence)
        convergence.push_back({c.spp, c.seconds, c.mse, c.relmse});
    const PassStats& st = s.render.stats;
    const nlohmann::json j = {
        {"name", s.name},
        {"spp_done", s.render.spp_done},
        {"seconds", s.render.seconds},
        {"samples", st.samples},
        {"rays", st.rays},
        {"invalid", {st.invalid.nan, st.invalid.inf, st.invalid.negative}},
        {"first_invalid", {st.first_invalid.x, st.first_invalid.y, st.first_invalid.sample}},
        {"active_pixels", s.render.active_pixels},
        {"converged", s.render.converged},
        {"next_spp", s.next_spp},
        {"convergence", std::move(convergence)},
        {"complete", s.complete}};
    const std::filesystem::path path = json_path(dir, index);
    const std::filesystem::path tmp = dir / (".tmp-" + path.filename().string());
    {
        std::ofstream f(tmp, std::ios::trunc);
        f << j.dump();
        f.flush();
        if (!f) throw std::runtime_error(tmp.string() + ": cannot write checkpoint");
    }
    std::filesystem::rename(tmp, path);
}

std::optional<StageCheckpoint> load_stage_checkpoint(const std::filesystem::path& dir, int index,
                                                     const std::string& name, int width,
                                                     int height) {
    std::ifstream f(json_path(dir, index));
    if (!f) return std::nullopt;
    try {
        const nlohmann::json j = nlohmann::json::parse(f);
        if (j.at("name").get<std::string>() != name) return std::nullopt;
        auto film = load_film(film_path(dir, index), width, height, false);
        if (!film || film->spp_done != j.at("spp_done").get<uint32_t>()) return std::nullopt;
        StageCheckpoint c;
        c.film = std::move(film->film);
        StageState& s = c.state;
        s.name = name;
        s.render.spp_done = film->spp_done;
        s.render.seconds = j.at("seconds").get<double>();
        PassStats& st = s.render.stats;
        st.samples = j.at("samples").get<uint64_t>();
        st.rays = j.at("rays").get<uint64_t>();
        const nlohmann::json& inv = j.at("invalid");
        st.invalid = {inv.at(0).get<uint64_t>(), inv.at(1).get<uint64_t>(),
                      inv.at(2).get<uint64_t>()};
        const nlohmann::json& first = j.at("first_invalid");
        st.first_invalid = {first.at(0).get<int>(), first.at(1).get<int>(),
                            first.at(2).get<uint32_t>()};
        s.render.active_pixels = j.at("active_pixels").get<size_t>();
        s.render.converged = j.at("converged").get<bool>();
        s.next_spp = j.at("next_spp").get<uint32_t>();
        for (const nlohmann::json& c : j.at("convergence"))
            s.convergence.push_back({c.at(0).get<uint32_t>(), c.at(1).get<double>(),
                                     c.at(2).get<double>(), c.at(3).get<double>()});
        s.complete = j.at("complete").get<bool>();
        if (s.next_spp == 0) return std::nullopt;
        return c;
    } catch (const nlohmann::json::exception&) {
        return std::nullopt;  // torn or foreign: render the stage again
    }
}

}  // namespace mist
