// The real `mist render` binary, run as a user would: files in, images and exit codes out.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "renderer/film/image_io.h"
#include "tests/app/cli_helpers.h"
#include "tests/support/small_scenes.h"

namespace mist::test {
namespace {

// A small diffuse box lit by a quad light: cheap, but every part of the path tracer runs.
const std::string kSmallScene = small_box_test(
    32, 24,
    "integrator pathtracer\nspp 4\nmaxdepth 3\nnexteventestimation mis\nimportancesampling brdf\n"
    "output small.png\n");

TEST(RenderCli, WritesExrWithMeanVarianceAndSampleChannels) {
    const auto scene = write_file("small.test", kSmallScene);
    const auto out = scratch("small.exr");
    const RunResult r = run_mist("render " + q(scene) + " -o " + q(out) + " --spp 8");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const ImageData img = read_image(out);
    EXPECT_EQ(img.width, 32);
    EXPECT_EQ(img.height, 24);
    for (const char* name : {"R", "G", "B", "variance.R", "variance.G", "variance.B", "samples"})
        EXPECT_GE(img.channel_index(name), 0) << name;
    const int samples = img.channel_index("samples"), var = img.channel_index("variance.G");
    double sum = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            for (int c = 0; c < img.channels; ++c) ASSERT_TRUE(std::isfinite(img.at(x, y, c)));
            EXPECT_EQ(img.at(x, y, samples), 8.0f);
            EXPECT_GE(img.at(x, y, var), 0.0f);
            sum += img.at(x, y, 1);
        }
    EXPECT_GT(sum, 0.0) << "the lit box rendered black";
}

TEST(RenderCli, DefaultOutputIsTheScenesOutputName) {
    const auto dir = scratch("default-output");
    std::filesystem::create_directories(dir);
    const auto scene = write_file("default-output/scene.test", kSmallScene);
    std::filesystem::remove(dir / "small.png");
    // Run from inside the scene's folder: the output lands in the working directory.
    const RunResult r =
        run_command("cd " + q(dir) + " && " + MIST_BINARY + " render scene.test --spp 1");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const ImageData img = read_image(dir / "small.png");
    EXPECT_EQ(img.width, 32);
    EXPECT_EQ(img.channels, 3);
}

TEST(RenderCli, StatsFileHasEveryPromisedKey) {
    const auto scene = write_file("stats.test", kSmallScene);
    const auto stats = scratch("stats.json");
    const RunResult r = run_mist("render " + q(scene) + " -o " + q(scratch("stats.png")) +
                                 " --stats " + q(stats) + " --set russian_roulette=off");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream f(stats);
    const nlohmann::json j = nlohmann::json::parse(f);
    for (const char* key :
         {"spp", "seconds", "rays", "samples_per_second", "rays_per_second", "mean_variance",
          "mean_relative_variance", "invalid_samples", "settings"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["spp"], 4);                               // from the scene file
    EXPECT_EQ(j["settings"]["russian_roulette"], false);  // --set wins over the file
    EXPECT_EQ(j["settings"]["nee"], "mis");
    EXPECT_EQ(j["settings"]["sampler"], "centered");  // course default for .test files
    EXPECT_EQ(j["invalid_samples"]["nan"], 0);
    // Camera rays alone are width * height * spp; bounces and shadow rays add more.
    EXPECT_GT(j["rays"].get<double>(), 32.0 * 24 * 4);
    EXPECT_GT(j["mean_variance"].get<double>(), 0.0);
}

TEST(RenderCli, TimeBudgetReportsTheSppReached) {
    const auto scene = write_file("timed.test", kSmallScene);
    const auto stats = scratch("timed.json");
    const RunResult r = run_mist("render " + q(scene) + " -o " + q(scratch("timed.exr")) +
                                 " --seconds 0.5 --stats " + q(stats));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream f(stats);
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_GE(j["spp"].get<int>(), 1);
    EXPECT_LT(j["seconds"].get<double>(), 5.0);
    const ImageData img = read_image(scratch("timed.exr"));
    EXPECT_EQ(img.at(0, 0, img.channel_index("samples")), j["spp"].get<float>());
}

TEST(RenderCli, SameSeedSameImageForAnyThreadCount) {
    const auto scene = write_file("threads.test", kSmallScene);
    const auto a = scratch("threads1.exr"), b = scratch("threads2.exr");
    ASSERT_EQ(run_mist("render " + q(scene) + " -o " + q(a) + " --threads 1 --seed 7").exit_code,
              0);
    ASSERT_EQ(run_mist("render " + q(scene) + " -o " + q(b) + " --threads 2 --seed 7").exit_code,
              0);
    const ImageData ia = read_image(a), ib = read_image(b);
    ASSERT_EQ(ia.pixels.size(), ib.pixels.size());
    EXPECT_TRUE(ia.pixels == ib.pixels);
    const auto c = scratch("threads-seed8.exr");
    ASSERT_EQ(run_mist("render " + q(scene) + " -o " + q(c) + " --threads 2 --seed 8").exit_code,
              0);
    EXPECT_FALSE(read_image(c).pixels == ia.pixels) << "the seed has no effect";
}

// kernel=wavefront as a user asks for it: the stats name the kernel that ran, and where it
// cannot run, the reason (on stderr too); a seed gives the same image on 1 and 2 threads. (Also
// the sanitizer build's exercise of the AVX2 kernel: CI runs this label under ASan and UBSan.)
TEST(RenderCli, WavefrontKernelRunsOrSaysWhyNot) {
    const auto scene = write_file("wavefront.test", kSmallScene);
    const auto stats = scratch("wavefront.json");
    auto render = [&](const std::string& extra, const std::filesystem::path& out) {
        return run_mist("render " + q(scene) + " -o " + q(out) + " --stats " + q(stats) +
                        " --set kernel=wavefront --seed 3 " + extra);
    };
    RunResult r = render("--threads 1", scratch("wavefront1.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    nlohmann::json j = nlohmann::json::parse(std::ifstream(stats));
    EXPECT_EQ(j["settings"]["kernel"], "wavefront");
    const bool runs = j["kernel"] == "wavefront";
    if (!runs) {  // a CPU without AVX2 and FMA, or a build without the kernel
        EXPECT_EQ(j["kernel"], "specialized");
        EXPECT_NE(j.value("kernel_fallback", "").find("AVX2"), std::string::npos) << j.dump();
    } else {
        EXPECT_TRUE(j["kernel_fallback"].is_null());
        EXPECT_EQ(j["invalid_samples"]["nan"], 0);
        EXPECT_GT(j["rays"].get<double>(), 32.0 * 24 * 4);
        r = render("--threads 2", scratch("wavefront2.exr"));
        ASSERT_EQ(r.exit_code, 0) << r.output;
        EXPECT_TRUE(read_image(scratch("wavefront1.exr")).pixels ==
                    read_image(scratch("wavefront2.exr")).pixels);
    }
    // It renders every path-tracer setting, technique AOVs included; only a
    // CPU without AVX2 and FMA (or a build without it) falls back, as said above.
    r = render("--set technique_aovs=on", scratch("wavefront-technique-aovs.exr"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    j = nlohmann::json::parse(std::ifstream(stats));
    EXPECT_EQ(j["kernel"], runs ? "wavefront" : "specialized");
    if (runs) {
        EXPECT_TRUE(j["kernel_fallback"].is_null()) << j.dump();
        EXPECT_EQ(r.output.find("kernel=wavefront:"), std::string::npos) << r.output;
    }
    // A misspelt kernel is refused with the choices.
    r = render("--set kernel=wavefrnt", scratch("wavefront-bad.exr"));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("expected one of auto, specialized, general, wavefront"),
              std::string::npos)
        << r.output;

    // The default, kernel=auto: the same kernel, and the stats say why where it is not the
    // wavefront, but nothing is printed (nobody asked for it).
    const auto plain = [&](const std::string& extra) {
        return run_mist("render " + q(scene) + " -o " + q(scratch("auto.exr")) + " --stats " +
                        q(stats) + " --seed 3 --threads 1 " + extra);
    };
    r = plain("");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    j = nlohmann::json::parse(std::ifstream(stats));
    EXPECT_EQ(j["settings"]["kernel"], "auto");
    EXPECT_EQ(j["kernel"], runs ? "wavefront" : "specialized");
    EXPECT_TRUE(read_image(scratch("auto.exr")).pixels ==
                read_image(scratch("wavefront1.exr")).pixels);
    r = plain("--set kernel=specialized");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    j = nlohmann::json::parse(std::ifstream(stats));
    EXPECT_EQ(j["kernel"], "specialized");
    EXPECT_TRUE(j["kernel_fallback"].is_null()) << j.dump();
    EXPECT_EQ(r.output.find("kernel=wavefront:"), std::string::npos) << r.output;
}

struct BadInputCase {
    const char* name;
    std::string args;
    std::string expected;  // substring of the one-line error
};

TEST(RenderCli, BadInputGivesOneLocatedLineAndExitCode2) {
    const auto good = write_file("good.test", kSmallScene);
    const auto broken =
        write_file("broken.test", "size 10 10\ncamera 0 0 1 0 0 0 0 1 0 45\nvertex 1 2\n");
    const auto unknown =
        write_file("unknown.test", "size 10 10\ncamera 0 0 1 0 0 0 0 1 0 45\nsphre 0 0 0 1\n");
    const BadInputCase cases[] = {
        {"missing file", "render " + q(scratch("nope.test")), "nope.test"},
        {"malformed line", "render " + q(broken), "broken.test:3"},
        {"unknown command", "render " + q(unknown), "did you mean 'sphere'"},
        {"unknown setting", "render " + q(good) + " --set spp_count=3", "did you mean 'spp'"},
        {"bad setting value", "render " + q(good) + " --set nee=maybe",
         "nee: expected one of off, on, mis"},
        {"not key=value", "render " + q(good) + " --set spp", "expected key=value"},
        {"bad output format", "render " + q(good) + " -o " + q(scratch("x.bmp")),
         "unsupported image format"},
        {"bad spp", "render " + q(good) + " --spp 0", "spp"},
        {"unknown format", "render " + q(write_file("scene.xyz", "")), "unsupported scene format"},
    };
    for (const auto& c : cases) {
        const RunResult r = run_mist(c.args);
        EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
        EXPECT_NE(r.output.find(c.expected), std::string::npos) << c.name << ": " << r.output;
        EXPECT_EQ(r.output.find("internal check failed"), std::string::npos) << c.name;
    }
}

TEST(RenderCli, UnwritableOutputFailsCleanly) {
    const auto scene = write_file("unwritable.test", kSmallScene);
    const RunResult r = run_mist("render " + q(scene) + " -o /nonexistent-dir/x.png --spp 1");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.output.find("/nonexistent-dir/x.png"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace mist::test
