#pragma once
// Everything `mist serve` can be told, with its defaults.
#include <filesystem>
#include <string>

#include "server/requests/job_request.h"
#include "server/units/work_units.h"

namespace mist::server {

struct ServerConfig {
    std::string host = "127.0.0.1";
    int port = 8080;  ///< 0 = any free port (printed at start-up)
    std::filesystem::path data_dir = "var";
    /// Empty: the embedded SQLite store in data_dir. Else a PostgreSQL URI (farm mode).
    std::string store_uri;
    std::filesystem::path scenes_dir =
        "scenes";     ///< where OBJ references in submitted scenes resolve
    int workers = 1;  ///< in-process workers (units rendered at once); 0 only with a store_uri
    int render_threads = 0;  ///< per job; 0 = all cores
    size_t max_queue = 1000;
    std::string token;  ///< empty = no authentication
    size_t max_body_bytes = 64u << 20;
    int http_threads = 16;          ///< started at once; more on demand, see max_connections
    int max_connections = 256;      ///< connections served at once (one thread each); more wait
    int http_timeout_seconds = 10;  ///< per read or write: a stalled client is dropped after it
    int max_event_streams = 8;
    double job_time_limit_seconds = 3600;  ///< over the sum of a job's units' render seconds
    UnitSizing unit_sizing;
    int max_attempts = 3;  ///< a unit failing (or its worker dying) this often fails its job
    JobLimits limits;
};

}  // namespace mist::server
