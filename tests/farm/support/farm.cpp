#include "tests/farm/support/farm.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <thread>

namespace mist::test {

Farm::Farm(const std::string& name, PgServerOptions pg_options)
    : m_dir(fresh_test_dir("farm-" + name)), m_pg(std::move(pg_options)) {
    m_pg.start();
}

MistServer& Farm::add_serve(std::vector<std::string> args) {
    std::vector<std::string> all = {"--store", m_pg.uri()};
    const bool has_workers = std::find(args.begin(), args.end(), "--workers") != args.end();
    if (!has_workers) all.insert(all.end(), {"--workers", "0"});
    if (std::find(args.begin(), args.end(), "--unit-tile") == args.end())
        all.insert(all.end(), kSmallUnits.begin(), kSmallUnits.end());
    all.insert(all.end(), args.begin(), args.end());
    m_serves.push_back(
        std::make_unique<MistServer>(m_dir / ("serve-" + std::to_string(m_serves.size())), all));
    return *m_serves.back();
}

WorkerProcess& Farm::add_worker(const std::string& name, std::vector<std::string> args,
                                const WorkerLaunch& launch) {
    if (std::find(args.begin(), args.end(), "--threads") == args.end())
        args.insert(args.end(), {"--threads", "1"});
    if (std::find(args.begin(), args.end(), "--lease") == args.end())
        args.insert(args.end(), {"--lease", "1.5"});
    m_workers.push_back(std::make_unique<WorkerProcess>(
        launch.store_uri.empty() ? m_pg.uri() : launch.store_uri, name, args, m_dir));
    m_workers.back()->set_launcher(launch.launcher);
    m_workers.back()->start();
    return *m_workers.back();
}

void Farm::stop_workers() {
    for (auto& w : m_workers) w->terminate();
    m_workers.clear();
}

json slow_job() {
    return cornell_job(64, 64, 2048, -1);
}

ImageData embedded_image(const json& job, const std::filesystem::path& dir,
                         const std::vector<std::string>& units) {
    std::vector<std::string> args = {"--workers", "1", "--threads", "2"};
    args.insert(args.end(), units.begin(), units.end());
    MistServer embedded(dir / "embedded", args);
    embedded.start();
    const int64_t id = job_id(embedded.submit(job));
    EXPECT_EQ(embedded.wait_finished(id, 60)["status"], "succeeded");
    return job_image(embedded, id, dir);
}

ImageData job_image(const MistServer& server, int64_t id, const std::filesystem::path& scratch) {
    const Reply r = server.get("/v1/jobs/" + std::to_string(id) + "/image.exr");
    if (r.status != 200)
        throw std::runtime_error("image.exr of job " + std::to_string(id) + ": " + r.describe());
    const std::filesystem::path file = scratch / ("job-" + std::to_string(id) + ".exr");
    std::ofstream(file, std::ios::binary) << r.body;
    return read_image(file);
}

::testing::AssertionResult same_pixels(const ImageData& a, const ImageData& b) {
    if (a.width != b.width || a.height != b.height || a.channel_names != b.channel_names)
        return ::testing::AssertionFailure() << "different sizes or channels";
    for (size_t i = 0; i < a.pixels.size(); ++i)
        if (std::memcmp(&a.pixels[i], &b.pixels[i], sizeof(float)) != 0) {
            const size_t px = i / size_t(a.channels);
            return ::testing::AssertionFailure()
                   << "pixel " << px % size_t(a.width) << "," << px / size_t(a.width) << " channel "
                   << a.channel_names[i % size_t(a.channels)] << ": " << a.pixels[i] << " vs "
                   << b.pixels[i];
        }
    return ::testing::AssertionSuccess();
}

json worker_entry(const MistServer& server, const std::string& name) {
    const Reply r = server.get("/v1/workers");
    if (r.status != 200) return nullptr;
    const json body = r.json_body();  // a temporary's member would dangle in the loop
    for (const json& w : body["workers"])
        if (w["name"] == name) return w;
    return nullptr;
}

void wait_worker_on_job(const MistServer& server, const std::string& name, int64_t job,
                        double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(timeout_s));
    json w;
    while (std::chrono::steady_clock::now() < deadline) {
        w = worker_entry(server, name);
        if (w.is_object() && w["current_unit"].is_object() &&
            w["current_unit"]["job"] == std::to_string(job))
            return;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    throw std::runtime_error("worker " + name + " never rendered a unit of job " +
                             std::to_string(job) + "; last seen: " + w.dump() +
                             "; /v1/workers: " + server.get("/v1/workers").describe());
}

}  // namespace mist::test
