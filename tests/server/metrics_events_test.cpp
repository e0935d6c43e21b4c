// /metrics (Prometheus text 0.0.4) against what was done, /readyz, /v1/schema, and the
// Server-Sent Events stream of a job, from the real `mist serve`.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <sstream>
#include <thread>

#include "tests/server/server_fixture.h"
#include "tests/support/test_paths.h"

namespace mist::test {
namespace {

namespace fs = std::filesystem;

TEST(PrometheusParser, AcceptsValidAndRejectsMalformedExpositions) {
    const PromText ok = parse_prometheus(
        "# HELP a_total Things.\n# TYPE a_total counter\na_total 3\n"
        "# TYPE g gauge\ng{kind=\"x\",other=\"y \\\"q\\\"\"} -1.5\n"
        "# TYPE h histogram\nh_bucket{le=\"1\"} 1\nh_bucket{le=\"+Inf\"} 2\nh_sum 3.5\nh_count "
        "2\n");
    EXPECT_TRUE(ok.errors.empty()) << ok.errors.front();
    EXPECT_EQ(ok.value("a_total"), 3.0);
    EXPECT_EQ(ok.value("g", {{"kind", "x"}, {"other", "y \"q\""}}), -1.5);
    for (const char* bad : {
             "a_total 3\n",                              // no TYPE
             "# TYPE a counter\na{x=1} 3\n",             // unquoted label
             "# TYPE a counter\na 3 4 5\n",              // trailing garbage
             "# TYPE a counter\na three\n",              // not a number
             "# TYPE a counter\na 1\na 2\n",             // duplicate series
             "# TYPE a counter\n# TYPE a gauge\na 1\n",  // two TYPEs
             "# TYPE a counter\na 1",                    // no final newline
             "# TYPE h histogram\nh_bucket{le=\"1\"} 2\nh_bucket{le=\"+Inf\"} 1\nh_sum 1\nh_count "
             "1\n",                                                                // not cumulative
             "# TYPE h histogram\nh_bucket{le=\"+Inf\"} 2\nh_sum 1\nh_count 3\n",  // +Inf != count
             "# TYPE a counter\n# TYPE b counter\na 1\nb 1\na{x=\"1\"} 1\n",       // not grouped
         })
        EXPECT_FALSE(parse_prometheus(bad).errors.empty()) << "accepted: " << bad;
}

TEST(ServerMetrics, PrometheusTextMatchesWhatWasDone) {
    MistServer server(fresh_test_dir() / "data",
                      {"--workers", "1", "--threads", "1", "--job-time-limit", "0.5"});
    server.start();
    int requests = 1;  // start() asked /healthz at least once

    // Failed: the time limit stops a long job. Canceled: one while queued behind it, one running.
    const int64_t failed = job_id(server.submit(long_job()));
    server.wait_rendering(failed);
    const int64_t queued = job_id(server.submit(cornell_job(16, 16, 1)));
    EXPECT_EQ(server.post("/v1/jobs/" + std::to_string(queued) + ":cancel", "", "").status, 200);
    const json f = server.wait_finished(failed, 10);
    EXPECT_EQ(f["status"], "failed");
    EXPECT_EQ(f["error"].value("code", ""), "time_limit") << f.dump();
    EXPECT_LT(f["progress"]["spp_done"].get<int64_t>(), 65536);
    EXPECT_EQ(server.get("/v1/jobs/" + std::to_string(failed) + "/image.exr").status, 409);
    const int64_t canceled = job_id(server.submit(long_job()));
    server.wait_rendering(canceled);
    EXPECT_EQ(server.post("/v1/jobs/" + std::to_string(canceled) + ":cancel", "", "").status, 200);
    // Succeeded: three, two of them on the same scene (a scene-cache hit).
    std::vector<int64_t> ok;
    ok.push_back(job_id(server.submit(cornell_job(16, 16, 2), {{"Idempotency-Key", "m1"}})));
    ok.push_back(job_id(server.submit(cornell_job(16, 16, 3))));
    ok.push_back(
        job_id(server.submit({{"scene_text", quad_test_scene(2)}, {"scene_format", "cse168"}})));
    // Not submissions: a replay, an invalid request, a validation.
    EXPECT_EQ(
        server.post_json("/v1/jobs", cornell_job(16, 16, 2), {{"Idempotency-Key", "m1"}}).status,
        202);
    EXPECT_EQ(server.post_json("/v1/jobs", {{"scene_text", "nonsense"}}).status, 422);
    EXPECT_EQ(server.post_json("/v1/jobs:validate", cornell_job(16, 16, 2)).status, 200);
    requests += 12;
    for (int64_t id : ok) EXPECT_EQ(server.wait_finished(id)["status"], "succeeded");
    requests += 3;
    EXPECT_EQ(server.wait_finished(canceled)["status"], "canceled");
    requests += 2;

    // Sums over the job records, to compare with the counters.
    const std::vector<json> jobs = server.list_all();
    ASSERT_EQ(jobs.size(), 6u);
    double samples = 0, rays = 0;
    int started = 0;
    for (const json& j : jobs) {
        if (j["stats"].is_object()) {
            samples += j["stats"]["samples"].get<double>();
            rays += j["stats"]["rays"].get<double>();
        }
        started += j["attempts"].get<int>();
    }
    EXPECT_EQ(started, 5);

    const Reply r = server.get("/metrics");
    ASSERT_EQ(r.status, 200);
    EXPECT_EQ(r.header("Content-Type").rfind("text/plain; version=0.0.4", 0), 0u)
        << r.header("Content-Type");
    // A job's final status can show a moment before its counters: wait until they add up.
    const PromText m = server.metrics_when([](const PromText& p) {
        double finished = 0;
        for (const char* s : {"succeeded", "failed", "canceled"})
            finished += p.value("mist_jobs_finished_total", {{"status", s}}).value_or(0);
        return finished >= 6 && p.value("mist_job_duration_seconds_count") >= 5.0;
    });
    for (const std::string& e : m.errors) ADD_FAILURE() << e;
    for (const auto& [family, type] : m.types)
        EXPECT_TRUE(m.helps.count(family)) << "no HELP for " << family;
    const std::map<std::string, std::string> expected_types = {
        {"mist_build_info", "gauge"},
        {"mist_jobs_submitted_total", "counter"},
        {"mist_jobs_finished_total", "counter"},
        {"mist_queue_depth", "gauge"},
        {"mist_running_jobs", "gauge"},
        {"mist_job_queue_wait_seconds", "histogram"},
        {"mist_job_duration_seconds", "histogram"},
        {"mist_samples_total", "counter"},
        {"mist_rays_total", "counter"},
        {"mist_invalid_samples_total", "counter"},
    };
    for (const auto& [family, type] : expected_types) {
        const auto it = m.types.find(family);
        if (it == m.types.end())
            ADD_FAILURE() << family << " missing";
        else
            EXPECT_EQ(it->second, type) << family;
    }
    for (const PromSample& s : m.samples)
        for (const auto& [label, value] : s.labels)
            EXPECT_TRUE(label == "status" || label == "state" || label == "kind" || label == "le" ||
                        label == "version")
                << s.name << " has label " << label << " (job ids must not be labels)";

    EXPECT_EQ(m.value("mist_jobs_submitted_total"), 6.0);
    EXPECT_EQ(m.value("mist_jobs_finished_total", {{"status", "succeeded"}}), 3.0);
    EXPECT_EQ(m.value("mist_jobs_finished_total", {{"status", "failed"}}), 1.0);
    EXPECT_EQ(m.value("mist_jobs_finished_total", {{"status", "canceled"}}), 2.0);
    EXPECT_EQ(m.value("mist_queue_depth"), 0.0);
    EXPECT_EQ(m.value("mist_running_jobs"), 0.0);
    EXPECT_EQ(m.value("mist_job_queue_wait_seconds_count"), 5.0)
        << "one observation per started job";
    EXPECT_EQ(m.value("mist_job_duration_seconds_count"), 5.0)
        << "one observation per job that ran and finished";
    EXPECT_GE(m.value("mist_job_duration_seconds_sum").value_or(0), 0.5)
        << "the time-limited job alone ran 0.5 s";
    EXPECT_EQ(m.value("mist_samples_total"), samples);
    EXPECT_EQ(m.value("mist_rays_total"), rays);
    for (const char* kind : {"nan", "inf", "negative"})
        EXPECT_EQ(m.value("mist_invalid_samples_total", {{"kind", kind}}), 0.0) << kind;
    EXPECT_GE(m.value("mist_http_requests_total").value_or(0), double(requests));
    // Every claimed unit looks its scene up; three scenes (the long Cornell box, the 16 px one
    // and the quad) are built once each.
    const double hits = m.value("mist_scene_cache_hits_total").value_or(-1);
    const double misses = m.value("mist_scene_cache_misses_total").value_or(-1);
    EXPECT_EQ(hits + misses, m.value("mist_units_claimed_total").value_or(-2));
    EXPECT_EQ(misses, 3.0) << "the same scene was built more than once";
    bool build_info = false;
    for (const PromSample& s : m.samples)
        if (s.name == "mist_build_info")
            build_info =
                s.value == 1 && s.labels.count("version") && !s.labels.at("version").empty();
    EXPECT_TRUE(build_info);

    // Probes and schemas.
    const Reply ready = server.get("/readyz");
    EXPECT_EQ(ready.status, 200) << ready.describe();
    EXPECT_EQ(ready.json_body().value("status", ""), "ready");
    const Reply schema = server.get("/v1/schema");
    ASSERT_EQ(schema.status, 200) << schema.describe();
    const json sj = schema.json_body();
    for (const char* name : {"scene", "settings"}) {
        std::ifstream file(source_dir() / "formats" / "schema" /
                           (std::string(name) + ".schema.json"));
        ASSERT_TRUE(file) << name;
        EXPECT_EQ(sj[name], json::parse(file))
            << "/v1/schema's " << name << " is not formats/schema/" << name << ".schema.json";
    }
    EXPECT_EQ(server.terminate(), 0);
}

/// Reads a whole event stream (until the server ends it); returns status, content type, body.
struct Stream {
    int status = -1;
    std::string type, body;
    double seconds = 0;
};
Stream read_stream(const MistServer& server, const std::string& path, double timeout_s = 30) {
    httplib::Client c = server.client(timeout_s);
    Stream s;
    const double t0 = now_s();
    auto res = c.Get(path, [&](const char* d, size_t n) {
        s.body.append(d, n);
        return now_s() - t0 < timeout_s;
    });
    s.seconds = now_s() - t0;
    if (res) {
        s.status = res->status;
        s.type = res->get_header_value("Content-Type");
        if (s.body.empty()) s.body = res->body;
    }
    return s;
}

TEST(ServerEvents, StreamsStatusAndProgressUntilTheJobFinishes) {
    MistServer server(fresh_test_dir() / "data",
                      {"--workers", "1", "--threads", "1", "--max-event-streams", "2"});
    server.start();
    const double sps = measure_samples_per_second(server);
    const int spp = spp_for_seconds(1.5, sps);
    const int64_t id = job_id(server.submit(cornell_job(32, 32, spp)));
    const Stream s = read_stream(server, "/v1/jobs/" + std::to_string(id) + "/events");
    ASSERT_EQ(s.status, 200) << s.body;
    EXPECT_EQ(s.type.rfind("text/event-stream", 0), 0u) << s.type;
    const auto events = parse_sse(s.body);
    ASSERT_FALSE(events.empty()) << s.body;
    EXPECT_EQ(events.front().first, "status") << s.body;
    int progress = 0, statuses = 0;
    int64_t last_spp = -1;
    std::string last_status;
    for (const auto& [event, data] : events) {
        const json d = json::parse(data, nullptr, false);
        ASSERT_FALSE(d.is_discarded()) << "event data is not JSON: " << data;
        if (event == "status") {
            ++statuses;
            EXPECT_EQ(job_id(d), id);
            last_status = d.value("status", "");
        } else if (event == "progress") {
            ++progress;
            const int64_t done = d["spp_done"].get<int64_t>();
            EXPECT_GE(done, last_spp) << "progress went backwards";
            last_spp = done;
            EXPECT_EQ(d["spp_total"], spp);
        } else {
            ADD_FAILURE() << "unexpected event " << event;
        }
    }
    EXPECT_EQ(last_status, "succeeded") << "the stream ends with the final state; body:\n"
                                        << s.body;
    EXPECT_EQ(last_spp, spp);
    EXPECT_GE(progress, 3) << "progress is reported while rendering:\n" << s.body;
    EXPECT_GE(statuses, 2) << s.body;

    // A finished job's stream says so at once and ends.
    const Stream done = read_stream(server, "/v1/jobs/" + std::to_string(id) + "/events", 5);
    EXPECT_EQ(done.status, 200);
    EXPECT_LT(done.seconds, 2.0);
    const auto de = parse_sse(done.body);
    ASSERT_FALSE(de.empty()) << done.body;
    EXPECT_EQ(json::parse(de.front().second).value("status", ""), "succeeded");
}

TEST(ServerEvents, StreamsBeyondTheCapAre429) {
    MistServer server(fresh_test_dir() / "data",
                      {"--workers", "1", "--threads", "1", "--max-event-streams", "2"});
    server.start();
    const int64_t id = job_id(server.submit(long_job()));
    server.wait_rendering(id);
    const std::string path = "/v1/jobs/" + std::to_string(id) + "/events";
    Stream streams[2];
    std::thread readers[2];
    for (int i = 0; i < 2; ++i)
        readers[i] = std::thread([&, i] { streams[i] = read_stream(server, path, 20); });
    // Both are open once the gauge says so.
    const double deadline = now_s() + 10;
    std::optional<double> open;
    while (now_s() < deadline) {
        open = parse_prometheus(server.metrics_text()).value("mist_event_streams");
        if (open == 2.0) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_EQ(open, 2.0);
    const Reply third = server.get(path, {}, 5);
    EXPECT_EQ(third.status, 429) << third.describe();
    EXPECT_EQ(third.error_code(), "too_many_streams");
    EXPECT_TRUE(third.has_header("Retry-After"));
    // Other requests are still served while the streams are open.
    EXPECT_EQ(server.get("/v1/jobs/" + std::to_string(id)).status, 200);

    // Canceling the job ends both streams with the final state.
    const double t0 = now_s();
    EXPECT_EQ(server.post("/v1/jobs/" + std::to_string(id) + ":cancel", "", "").status, 200);
    for (auto& t : readers) t.join();
    EXPECT_LT(now_s() - t0, 5.0);
    for (const Stream& s : streams) {
        EXPECT_EQ(s.status, 200);
        const auto ev = parse_sse(s.body);
        ASSERT_FALSE(ev.empty()) << s.body;
        std::string last;
        for (const auto& [e, d] : ev)
            if (e == "status") last = json::parse(d).value("status", "");
        EXPECT_EQ(last, "canceled") << s.body;
    }
    const PromText after =
        server.metrics_when([](const PromText& p) { return p.value("mist_event_streams") == 0.0; });
    EXPECT_EQ(after.value("mist_event_streams"), 0.0) << "streams not released";
    EXPECT_EQ(read_stream(server, path, 5).status, 200) << "a slot is free again";
}

}  // namespace
}  // namespace mist::test
