// What a job stores of its request: everything a worker needs, wherever it runs.
#include "server/requests/job_request.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/test_paths.h"

namespace mist {
namespace {

namespace fs = std::filesystem;
using test::output_dir;
using test::source_dir;

nlohmann::json obj_job() {
    return {
        {"scene",
         {{"version", 1},
          {"camera",
           {{"width", 16},
            {"height", 16},
            {"eye", {0, 0, 5}},
            {"look_at", {0, 0, 0}},
            {"up", {0, 1, 0}},
            {"fovy", 45}}},
          {"materials", {{"grey", {{"type", "diffuse"}, {"kd", {0.5, 0.5, 0.5}}}}}},
          {"objects",
           {{{"type", "obj"},
             {"file", "pentagon.obj"},
             {"material", "grey"},
             {"transform", {{{"translate", {0.25, -0.5, 0}}}}}}}},
          {"lights", {{{"type", "point"}, {"position", {0, 0, 3}}, {"intensity", {1, 1, 1}}}}}}},
        {"settings", {{"spp", 1}}}};
}

// A scene that reads a mesh from a file is stored with the mesh written in: the spec parses
// where that file does not exist (a worker on another host), into the same triangles.
TEST(JobRequestSpec, MeshesFromFilesAreWrittenIntoTheStoredScene) {
    SceneJsonOptions options;
    options.base_dir = source_dir() / "tests" / "data" / "obj";
    const JobRequest req = parse_job_request(obj_job(), options, JobLimits{});
    const nlohmann::json spec = req.to_spec();
    EXPECT_EQ(spec.dump().find("pentagon.obj\""), std::string::npos)
        << "the stored scene still names the file";
    SceneJsonOptions elsewhere;
    elsewhere.base_dir = output_dir() / "no-such-scenes-folder";
    const JobRequest again = job_request_from_spec(spec, elsewhere);
    ASSERT_EQ(again.desc.meshes.size(), req.desc.meshes.size());
    for (size_t i = 0; i < req.desc.meshes.size(); ++i) {
        const MeshDesc &a = req.desc.meshes[i], &b = again.desc.meshes[i];
        ASSERT_EQ(a.positions.size(), b.positions.size());
        for (size_t v = 0; v < a.positions.size(); ++v)
            for (int c = 0; c < 3; ++c)
                EXPECT_EQ(a.positions[v][c], b.positions[v][c]) << "vertex " << v;
        EXPECT_EQ(a.triangles, b.triangles);
        EXPECT_EQ(a.triangle_materials, b.triangle_materials);
    }
    // Negative control: the request as sent does not parse where the file is missing.
    EXPECT_THROW(parse_job_request(obj_job(), elsewhere, JobLimits{}), InputError);
}

}  // namespace
}  // namespace mist
