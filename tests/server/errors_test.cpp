// Every error status the API promises, from the real `mist serve`: 400, 401, 404, 409, 413,
// 415, 422 and 429, each in the one error shape {"error": {"code", "message", "path"?}}.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "tests/server/server_fixture.h"
#include "tests/support/test_paths.h"

namespace mist::test {
namespace {

namespace fs = std::filesystem;

/// `r` is an error answer with this status and code in the API's shape.
void expect_error(const Reply& r, int status, const std::string& code,
                  const std::string& context = "") {
    SCOPED_TRACE(context);
    EXPECT_EQ(r.status, status) << r.describe();
    EXPECT_EQ(r.header("Content-Type").rfind("application/json", 0), 0u)
        << r.header("Content-Type");
    const json j = json::parse(r.body, nullptr, false);
    ASSERT_TRUE(j.is_object() && j.contains("error") && j["error"].is_object()) << r.describe();
    EXPECT_EQ(j["error"].value("code", ""), code) << r.describe();
    EXPECT_TRUE(j["error"].contains("message") && j["error"]["message"].is_string() &&
                !j["error"]["message"].get<std::string>().empty())
        << r.describe();
}

std::string error_path(const Reply& r) {
    const json j = json::parse(r.body, nullptr, false);
    if (!j.is_object() || !j.contains("error") || !j["error"].contains("path")) return "";
    return j["error"]["path"].get<std::string>();
}

TEST(ServerErrors, MalformedJsonIs400WithTheLocation) {
    MistServer server(fresh_test_dir() / "data", {"--threads", "1"});
    server.start();
    Reply r = server.post("/v1/jobs", R"({"scene": x})");
    expect_error(r, 400, "malformed_json");
    EXPECT_EQ(error_path(r), "body:1:11") << r.describe();

    r = server.post("/v1/jobs", "{\n  \"scene\": {\n    \"camera\": [1, 2,,]\n  }\n}");
    expect_error(r, 400, "malformed_json");
    EXPECT_EQ(error_path(r).rfind("body:3:", 0), 0u) << r.describe();

    r = server.post("/v1/jobs", "");
    expect_error(r, 400, "malformed_json", "empty body");
    r = server.post("/v1/jobs:validate", "[1, 2");
    expect_error(r, 400, "malformed_json", "validate");

    // Query parameters of the list.
    for (const char* q : {"status=bogus", "limit=0", "limit=501", "limit=abc", "before=x"})
        expect_error(server.get(std::string("/v1/jobs?") + q), 400, "bad_request", q);
    EXPECT_EQ(error_path(server.get("/v1/jobs?status=bogus")), "status");
    EXPECT_TRUE(server.list_all().empty());
}

TEST(ServerErrors, TokenFileRequiresBearerTokenOnV1Only) {
    const fs::path dir = fresh_test_dir();
    const std::string token = "s3cret-token-0123456789abcdef";
    std::ofstream(dir / "token") << token << "\n";
    MistServer server(dir / "data", {"--threads", "1", "--token-file", (dir / "token").string()});
    server.start();

    Reply r = server.get("/v1/jobs");
    expect_error(r, 401, "unauthorized", "no token");
    EXPECT_EQ(r.header("WWW-Authenticate"), "Bearer");
    expect_error(server.get("/v1/jobs", {{"Authorization", "Bearer wrong-token-0123456789abcdef"}}),
                 401, "unauthorized", "wrong token");
    expect_error(server.get("/v1/jobs", {{"Authorization", "Bearer " + token + "x"}}), 401,
                 "unauthorized", "longer");
    expect_error(server.get("/v1/jobs", {{"Authorization", token}}), 401, "unauthorized",
                 "no Bearer prefix");
    expect_error(server.post_json("/v1/jobs", cornell_job(16, 16, 1)), 401, "unauthorized", "POST");
    expect_error(server.get("/v1/schema"), 401, "unauthorized", "schema");
    const std::string raw = server.raw(
        "POST /v1/jobs/1:cancel HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(raw.rfind("HTTP/1.1 401", 0), 0u) << "body-less cancel skips authentication: " << raw;

    // Probes stay open.
    for (const char* p : {"/healthz", "/readyz", "/metrics"})
        EXPECT_EQ(server.get(p).status, 200) << p;

    const httplib::Headers auth = {{"Authorization", "Bearer " + token}};
    r = server.get("/v1/jobs", auth);
    EXPECT_EQ(r.status, 200) << r.describe();
    server.set_default_headers(auth);
    const int64_t id = job_id(server.submit(cornell_job(16, 16, 1)));
    EXPECT_EQ(server.wait_finished(id)["status"], "succeeded");
    EXPECT_EQ(server.list_all().size(), 1u) << "a rejected POST created a job";
    EXPECT_EQ(server.terminate(), 0);

    // A token too short to be a secret: the server refuses to start.
    std::ofstream(dir / "short") << "abc\n";
    MistServer weak(dir / "data2", {"--token-file", (dir / "short").string()});
    EXPECT_THROW(weak.start(), std::runtime_error);
    EXPECT_FALSE(weak.running());
}

TEST(ServerErrors, NotFoundForUnknownJobsRoutesAndIds) {
    MistServer server(fresh_test_dir() / "data", {"--threads", "1"});
    server.start();
    for (const char* p :
         {"/v1/jobs/424242", "/v1/jobs/424242/image.exr", "/v1/jobs/424242/preview.png",
          "/v1/jobs/424242/events", "/v1/jobs/0", "/v1/jobs/99999999999999999999999999",
          "/v1/jobs/abc", "/v1/jobs/-1", "/v1/jobs/1/image.jpg", "/v2/jobs", "/nothing/here"})
        expect_error(server.get(p), 404, "not_found", p);
    expect_error(server.del("/v1/jobs/424242"), 404, "not_found", "DELETE");
    expect_error(server.del("/v1/jobs/abc"), 404, "not_found", "DELETE abc");
    expect_error(server.post("/v1/jobs/424242:cancel", "", ""), 404, "not_found", "cancel");
    expect_error(server.post("/v1/jobs/99999999999999999999:cancel", "", ""), 404, "not_found",
                 "cancel huge");
    const Reply r = server.get("/v2/jobs");
    EXPECT_NE(r.body.find("/v2/jobs"), std::string::npos)
        << "the message names the path: " << r.describe();
}

TEST(ServerErrors, BodyTooLargeIs413) {
    MistServer server(fresh_test_dir() / "data", {"--threads", "1", "--max-body", "2048"});
    server.start();
    // Small enough: accepted.
    const std::string small =
        json{{"scene_text", quad_test_scene(1)}, {"scene_format", "cse168"}}.dump();
    ASSERT_LT(small.size(), 2048u);
    EXPECT_EQ(server.post("/v1/jobs", small).status, 202);
    // Over the limit (valid JSON, otherwise fine): 413.
    const std::string big = json{
        {"scene_text", quad_test_scene(1) + "# " + std::string(3000, 'x') + "\n"},
        {"scene_format",
         "cse168"}}.dump();
    const Reply r = server.post("/v1/jobs", big);
    expect_error(r, 413, "payload_too_large");
    EXPECT_EQ(server.list_all().size(), 1u);
}

// --max-body bounds what the server reads into memory, however the body is framed: chunked, or
// without any length (read until the client half-closes the connection).
TEST(ServerErrors, BodyLimitHoldsWithoutContentLength) {
    MistServer server(fresh_test_dir() / "data", {"--threads", "1", "--max-body", "2048"});
    server.start();
    const std::string big = json{
        {"scene_text", quad_test_scene(1) + "# " + std::string(3000, 'x') + "\n"},
        {"scene_format",
         "cse168"}}.dump();
    std::string chunked =
        "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n"
        "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n";
    for (size_t i = 0; i < big.size(); i += 1000) {
        const std::string part = big.substr(i, 1000);
        char len[16];
        std::snprintf(len, sizeof len, "%zx\r\n", part.size());
        chunked += len + part + "\r\n";
    }
    chunked += "0\r\n\r\n";
    const std::string raw = server.raw(chunked);
    EXPECT_TRUE(raw.rfind("HTTP/1.1 413", 0) == 0 || raw.rfind("HTTP/1.1 411", 0) == 0)
        << "chunked body of " << big.size()
        << " bytes over --max-body 2048: " << raw.substr(0, 300);
    const std::string unframed = server.raw(
        "POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
        "application/json\r\nConnection: close\r\n\r\n" +
            big,
        5, /*half_close=*/true);
    EXPECT_FALSE(unframed.rfind("HTTP/1.1 202", 0) == 0)
        << "body without Content-Length of " << big.size()
        << " bytes over --max-body 2048: " << unframed.substr(0, 300);
    EXPECT_TRUE(server.list_all().empty()) << "a body over the limit was accepted";
}

TEST(ServerErrors, WrongContentTypeIs415) {
    MistServer server(fresh_test_dir() / "data", {"--threads", "1"});
    server.start();
    const std::string body = cornell_job(16, 16, 1).dump();
    expect_error(server.post("/v1/jobs", body, "text/plain"), 415, "unsupported_media_type",
                 "text/plain");
    expect_error(server.post("/v1/jobs", body, "application/x-www-form-urlencoded"), 415,
                 "unsupported_media_type", "form");
    expect_error(server.post("/v1/jobs:validate", body, "text/plain"), 415,
                 "unsupported_media_type", "validate");
    const std::string raw =
        server.raw("POST /v1/jobs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: " +
                   std::to_string(body.size()) + "\r\nConnection: close\r\n\r\n" + body);
    EXPECT_EQ(raw.rfind("HTTP/1.1 415", 0), 0u) << "no Content-Type: " << raw.substr(0, 300);
    EXPECT_TRUE(server.list_all().empty());
    EXPECT_EQ(server.post("/v1/jobs", body, "application/json; charset=utf-8").status, 202);
}

TEST(ServerErrors, InvalidSceneIs422WithJsonPointersToEveryProblem) {
    MistServer server(fresh_test_dir() / "data", {"--threads", "1", "--max-spp", "1000"});
    server.start();
    json body = cornell_job(16, 16, 1);
    body["scene"]["materials"]["x"] = {
        {"type", "ggx"}, {"kd", {0, 0, 0}}, {"ks", {1, 1, 1}}, {"roughness", -1}};
    body["settings"]["spp"] = 0;
    Reply r = server.post_json("/v1/jobs", body);
    expect_error(r, 422, "invalid_request");
    const json e = json::parse(r.body, nullptr, false);
    ASSERT_TRUE(e.is_object());
    EXPECT_EQ(error_path(r), "/scene/materials/x/roughness") << r.describe();
    ASSERT_TRUE(e["error"].contains("details") && e["error"]["details"].is_array()) << r.describe();
    std::set<std::string> paths;
    for (const json& d : e["error"]["details"]) {
        paths.insert(d.value("path", ""));
        EXPECT_FALSE(d.value("message", "").empty()) << d.dump();
    }
    EXPECT_TRUE(paths.count("/scene/materials/x/roughness")) << r.describe();
    EXPECT_TRUE(paths.count("/settings/spp")) << r.describe();

    // One problem each: no details, the pointer in path.
    struct Case {
        json body;
        std::string path;
    };
    json unknown = cornell_job(16, 16, 1);
    unknown["colour"] = "red";
    json both = cornell_job(16, 16, 1);
    both["scene_text"] = quad_test_scene(1);
    json over = cornell_job(16, 16, 1);
    over["settings"]["spp"] = 5000;
    json bad_output = cornell_job(16, 16, 1);
    bad_output["outputs"] = {"exr", "tiff"};
    json bad_setting = cornell_job(16, 16, 1);
    bad_setting["settings"]["integrator"] = "magic";
    json bad_priority = cornell_job(16, 16, 1);
    bad_priority["priority"] = 5000;
    json long_name = cornell_job(16, 16, 1);
    long_name["name"] = std::string(201, 'n');
    const std::vector<Case> cases = {
        {unknown, "/colour"},
        {both, "/scene"},
        {over, "/settings/spp"},
        {bad_output, "/outputs/1"},
        {bad_setting, "/settings/integrator"},
        {bad_priority, "/priority"},
        {long_name, "/name"},
        {{{"scene_text", quad_test_scene(1)}, {"scene_format", "pbrt"}}, "/scene_format"},
        {{{"scene_text", "size 16 16\nbogus 1 2 3\n"}, {"scene_format", "cse168"}}, "/scene_text"},
    };
    for (const Case& c : cases) {
        r = server.post_json("/v1/jobs", c.body);
        expect_error(r, 422, "invalid_request", c.path);
        EXPECT_EQ(error_path(r), c.path) << r.describe();
    }
    r = server.post_json("/v1/jobs",
                         {{"scene_text", "size 16 16\nbogus 1 2 3\n"}, {"scene_format", "cse168"}});
    EXPECT_NE(r.body.find("line 2"), std::string::npos)
        << "the .test line is in the message: " << r.describe();
    r = server.post_json("/v1/jobs:validate", body);
    expect_error(r, 422, "invalid_request", "validate");
    EXPECT_TRUE(server.list_all().empty()) << "an invalid submission was queued";
}

// OBJ references resolve only inside --scenes: no "..", no absolute paths, no links leading out.
TEST(ServerErrors, ObjFilesOutsideTheScenesFolderAre422) {
    const fs::path dir = fresh_test_dir();
    const fs::path scenes = dir / "scenes", outside = dir / "outside";
    fs::create_directories(scenes / "meshes");
    fs::create_directories(outside);
    for (const char* f : {"cube.obj", "cube.mtl"}) {
        fs::copy_file(source_dir() / "scenes" / "meshes" / f, scenes / "meshes" / f);
        fs::copy_file(source_dir() / "scenes" / "meshes" / f, outside / f);
    }
    fs::create_symlink(outside / "cube.obj", scenes / "escape.obj");
    fs::create_directory_symlink(outside, scenes / "linkdir");
    MistServer server(dir / "data", {"--threads", "1"});
    server.set_scenes_dir(scenes);
    server.start();

    auto with_obj = [](const std::string& file) {
        json body = cornell_job(16, 16, 1);
        body["scene"]["objects"].push_back(
            {{"type", "obj"},
             {"file", file},
             {"material", "white"},
             {"transform", json::array({json{{"scale", {0.2, 0.2, 0.2}}}})}});
        return body;
    };
    const size_t index = cornell_scene(16, 16)["objects"].size();
    const std::string pointer = "/scene/objects/" + std::to_string(index) + "/file";
    const int64_t ok = job_id(server.submit(with_obj("meshes/cube.obj")));
    EXPECT_EQ(server.wait_finished(ok)["status"], "succeeded");
    for (const std::string& bad :
         {std::string("../outside/cube.obj"), std::string("meshes/../../outside/cube.obj"),
          (outside / "cube.obj").string(), std::string("escape.obj"),
          std::string("linkdir/cube.obj"), std::string("meshes/missing.obj")}) {
        const Reply r = server.post_json("/v1/jobs", with_obj(bad));
        expect_error(r, 422, "invalid_request", bad);
        EXPECT_EQ(error_path(r), pointer) << bad << ": " << r.describe();
    }
    EXPECT_EQ(server.list_all().size(), 1u);
}

TEST(ServerErrors, FullQueueIs429WithRetryAfter) {
    MistServer server(fresh_test_dir() / "data",
                      {"--threads", "1", "--workers", "1", "--max-queue", "2"});
    server.start();
    const int64_t running = job_id(server.submit(long_job()));
    server.wait_rendering(running);  // it left the queue
    const json q1 = server.submit(cornell_job(16, 16, 1), {{"Idempotency-Key", "q1"}});
    const json q2 = server.submit(cornell_job(16, 16, 2));
    Reply r = server.post_json("/v1/jobs", cornell_job(16, 16, 3));
    expect_error(r, 429, "queue_full");
    ASSERT_TRUE(r.has_header("Retry-After")) << r.describe();
    EXPECT_GT(std::stoi(r.header("Retry-After")), 0);
    // A retry of an accepted job is still answered.
    r = server.post_json("/v1/jobs", cornell_job(16, 16, 1), {{"Idempotency-Key", "q1"}});
    EXPECT_EQ(r.status, 202) << r.describe();
    EXPECT_EQ(job_id(r.json_body()), job_id(q1));
    // The same key with another body while full: still a conflict, not "full".
    expect_error(server.post_json("/v1/jobs", cornell_job(16, 16, 4), {{"Idempotency-Key", "q1"}}),
                 422, "idempotency_conflict");
    PromText m = parse_prometheus(server.metrics_text());
    EXPECT_EQ(m.value("mist_queue_depth"), 2.0);
    EXPECT_EQ(m.value("mist_running_jobs"), 1.0);

    // Room again after a cancel.
    EXPECT_EQ(server.post("/v1/jobs/" + std::to_string(job_id(q2)) + ":cancel", "", "").status,
              200);
    const int64_t q3 = job_id(server.submit(cornell_job(16, 16, 3)));
    EXPECT_EQ(server.list_all().size(), 4u);
    EXPECT_EQ(server.post("/v1/jobs/" + std::to_string(running) + ":cancel", "", "").status, 200);
    EXPECT_EQ(server.wait_finished(job_id(q1))["status"], "succeeded");
    EXPECT_EQ(server.wait_finished(q3)["status"], "succeeded");
}

}  // namespace
}  // namespace mist::test
