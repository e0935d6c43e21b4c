#pragma once
// A whole farm for a test: a throwaway PostgreSQL server, `mist serve --store` coordinators and
// `mist worker` processes, all real, with the helpers the farm tests share (the slow job and the
// embedded server's image of a job, images by id, waiting on /v1/workers).
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "renderer/film/image_io.h"
#include "tests/farm/support/pg_server.h"
#include "tests/farm/support/worker_process.h"
#include "tests/server/server_fixture.h"

namespace mist::test {

/// Units small enough that a test job has a few dozen of them (32 px tiles, 6144 samples):
/// milliseconds each.
inline const std::vector<std::string> kSmallUnits = {"--unit-tile", "32", "--unit-samples", "6144"};
/// Units of a fraction of a second on one thread (32 px tiles, 2^19 samples of unbounded
/// paths), for the tests that stop a worker in the middle of one.
inline const std::vector<std::string> kSlowUnits = {"--unit-tile", "32", "--unit-samples",
                                                    "524288"};

/// Where Farm::add_worker runs a worker and how it reaches the store.
struct WorkerLaunch {
    std::string store_uri;              ///< empty: the farm's pg().uri()
    std::vector<std::string> launcher;  ///< run under it (WorkerProcess::set_launcher)
};

class Farm {
  public:
    explicit Farm(const std::string& name, PgServerOptions pg_options = {});

    PgServer& pg() { return m_pg; }
    const std::filesystem::path& dir() const { return m_dir; }
    /// A `mist serve --store` (not started): --workers 0 and kSmallUnits unless `args` say.
    MistServer& add_serve(std::vector<std::string> args = {});
    /// A started `mist worker`: 1 thread and a 1.5 s lease unless `args` say otherwise.
    WorkerProcess& add_worker(const std::string& name, std::vector<std::string> args = {},
                              const WorkerLaunch& launch = {});
    MistServer& serve(size_t i = 0) { return *m_serves.at(i); }
    std::vector<std::unique_ptr<WorkerProcess>>& workers() { return m_workers; }
    void stop_workers();

  private:
    std::filesystem::path m_dir;
    PgServer m_pg;
    std::vector<std::unique_ptr<MistServer>> m_serves;
    std::vector<std::unique_ptr<WorkerProcess>> m_workers;
};

/// 64 x 64 at 2048 spp of unbounded paths, in kSlowUnits: 16 units of a fraction of a second.
json slow_job();
/// The image the embedded server makes of `job` with the same unit sizes (a scratch server
/// under `dir`).
ImageData embedded_image(const json& job, const std::filesystem::path& dir,
                         const std::vector<std::string>& units = kSmallUnits);
/// image.exr of a succeeded job, decoded.
ImageData job_image(const MistServer& server, int64_t id, const std::filesystem::path& scratch);
/// Every channel of every pixel equal, bit for bit; the first difference otherwise.
::testing::AssertionResult same_pixels(const ImageData& a, const ImageData& b);
/// /v1/workers' entry for `name` (null when absent).
json worker_entry(const MistServer& server, const std::string& name);
/// Waits until `name` renders a unit of job `job` (its current_unit); throws after timeout_s.
void wait_worker_on_job(const MistServer& server, const std::string& name, int64_t job,
                        double timeout_s = 30);

}  // namespace mist::test
