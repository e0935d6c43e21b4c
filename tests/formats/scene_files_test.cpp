// File references inside scene documents (formats/scene_files.h) never leave the scene folder, and
// scene files load by extension (formats/scene_loader.h).
#include "formats/scene_files.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "formats/diagnostics.h"
#include "formats/scene_loader.h"
#include "renderer/scene/scene.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

namespace fs = std::filesystem;

fs::path obj_dir() {
    return test::source_dir() / "tests" / "data" / "obj";
}

void write_file(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
}

/// A fresh scratch tree under output_dir():
///   root/base/{a.obj, sub/b.obj, link_in.obj -> a.obj, link_out.obj -> ../outside/secret.obj,
///              dir_out -> ../outside, dir_in -> sub, sibling.obj -> ../base2/evil.obj}
///   root/outside/secret.obj, root/base2/evil.obj
class SceneFiles : public ::testing::Test {
  protected:
    void SetUp() override {
        root = test::output_dir() / "scene_files_test" /
               ::testing::UnitTest::GetInstance()->current_test_info()->name();
        fs::remove_all(root);
        base = root / "base";
        write_file(base / "a.obj", "v 0 0 0\n");
        write_file(base / "sub" / "b.obj", "v 0 0 0\n");
        write_file(root / "outside" / "secret.obj", "v 0 0 0\n");
        write_file(root / "base2" / "evil.obj", "v 0 0 0\n");
        fs::create_symlink("a.obj", base / "link_in.obj");
        fs::create_symlink("../outside/secret.obj", base / "link_out.obj");
        fs::create_symlink(root / "outside" / "secret.obj", base / "link_out_absolute.obj");
        fs::create_directory_symlink("../outside", base / "dir_out");
        fs::create_directory_symlink("sub", base / "dir_in");
        fs::create_symlink("../base2/evil.obj", base / "sibling.obj");
        fs::create_symlink("nowhere.obj", base / "dangling.obj");
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(root, ec);
    }

    std::optional<fs::path> resolve(const std::string& ref) {
        return resolve_scene_file(base, ref, why);
    }

    fs::path root, base;
    std::string why;
};

TEST_F(SceneFiles, PlainRelativeFilesResolve) {
    const auto a = resolve("a.obj");
    ASSERT_TRUE(a.has_value()) << why;
    EXPECT_EQ(*a, fs::canonical(base / "a.obj"));
    const auto b = resolve("sub/b.obj");
    ASSERT_TRUE(b.has_value()) << why;
    EXPECT_EQ(*b, fs::canonical(base / "sub" / "b.obj"));
    const auto dot = resolve("./sub/./b.obj");
    ASSERT_TRUE(dot.has_value()) << why;
    EXPECT_EQ(*dot, *b);
}

TEST_F(SceneFiles, MissingFilesAndFolders) {
    EXPECT_FALSE(resolve("bunny.obj").has_value());
    EXPECT_EQ(why, "file not found: bunny.obj");
    EXPECT_FALSE(resolve("sub/none.obj").has_value());
    EXPECT_EQ(why, "file not found: sub/none.obj");
    EXPECT_FALSE(resolve("sub").has_value());  // a folder is not a file
    EXPECT_EQ(why, "file not found: sub");
    EXPECT_FALSE(resolve("dangling.obj").has_value());
    EXPECT_EQ(why, "file not found: dangling.obj");
    std::string w;
    EXPECT_FALSE(resolve_scene_file(root / "no_such_folder", "a.obj", w).has_value());
    EXPECT_EQ(w, "scene folder not found: " + (root / "no_such_folder").string());
}

TEST_F(SceneFiles, AbsolutePathsAreRejected) {
    const std::string abs = (base / "a.obj").string();  // exists, and is inside the base
    EXPECT_FALSE(resolve(abs).has_value());
    EXPECT_EQ(why, "must be a relative path inside the scene folder, got '" + abs + "'");
    EXPECT_FALSE(resolve("/etc/passwd").has_value());
    EXPECT_NE(why.find("must be a relative path"), std::string::npos) << why;
    EXPECT_FALSE(resolve("").has_value());
    EXPECT_NE(why.find("must be a relative path"), std::string::npos) << why;
}

TEST_F(SceneFiles, DotDotIsRejected) {
    for (const std::string ref :
         {"../outside/secret.obj", "sub/../a.obj", "..", "sub/..", "./../base/a.obj"}) {
        SCOPED_TRACE(ref);
        EXPECT_FALSE(resolve(ref).has_value());
        EXPECT_EQ(why, "must not leave the scene folder ('..' in '" + ref + "')");
    }
    // Not a ".." component: a name that merely starts with dots.
    write_file(base / "..hidden.obj", "v 0 0 0\n");
    EXPECT_TRUE(resolve("..hidden.obj").has_value()) << why;
}

TEST_F(SceneFiles, SymlinksLeadingOutsideAreRejected) {
    for (const std::string ref :
         {"link_out.obj", "link_out_absolute.obj", "dir_out/secret.obj", "sibling.obj"}) {
        SCOPED_TRACE(ref);
        EXPECT_FALSE(resolve(ref).has_value());
        EXPECT_EQ(why, "must not leave the scene folder (a link in '" + ref + "' leads outside)");
    }
}

TEST_F(SceneFiles, SymlinksInsideAreAccepted) {
    const auto f = resolve("link_in.obj");
    ASSERT_TRUE(f.has_value()) << why;
    EXPECT_EQ(*f, fs::canonical(base / "a.obj"));
    const auto d = resolve("dir_in/b.obj");
    ASSERT_TRUE(d.has_value()) << why;
    EXPECT_EQ(*d, fs::canonical(base / "sub" / "b.obj"));
}

TEST_F(SceneFiles, BaseThroughASymlinkStillWorks) {
    fs::create_directory_symlink(base, root / "base_link");
    std::string w;
    const auto a = resolve_scene_file(root / "base_link", "a.obj", w);
    ASSERT_TRUE(a.has_value()) << w;
    EXPECT_EQ(*a, fs::canonical(base / "a.obj"));
    EXPECT_FALSE(resolve_scene_file(root / "base_link", "link_out.obj", w).has_value());
    // A relative base is taken from the working directory; "" means ".".
    const fs::path cwd = fs::current_path();
    fs::current_path(base);
    EXPECT_TRUE(resolve_scene_file("", "a.obj", w).has_value()) << w;
    EXPECT_TRUE(resolve_scene_file(".", "sub/b.obj", w).has_value()) << w;
    fs::current_path(cwd);
}

TEST_F(SceneFiles, ResolvesTheCommittedTestData) {
    std::string why;
    const auto p = resolve_scene_file(obj_dir(), "quad.obj", why);
    ASSERT_TRUE(p.has_value()) << why;
    EXPECT_TRUE(fs::is_regular_file(*p));
    EXPECT_EQ(p->filename(), "quad.obj");
    EXPECT_FALSE(resolve_scene_file(obj_dir(), "../json/triangle.obj", why).has_value());
}

// ---- load_scene_file ----

TEST_F(SceneFiles, LoadSceneFileByExtension) {
    const LoadedScene j =
        load_scene_file(test::source_dir() / "tests" / "data" / "json" / "scene_with_obj.json");
    EXPECT_EQ(j.scene.meshes.size(), 1u);
    EXPECT_EQ(j.settings.size(), 2u);
    EXPECT_NO_THROW(build_scene(j.scene));

    const fs::path course = test::cse168_dir() / "scenes" / "hw2" / "analytic.test";
    if (fs::exists(course)) {
        const LoadedScene t = load_scene_file(course);
        EXPECT_FALSE(t.scene.meshes.empty());
        EXPECT_FALSE(t.settings.empty());  // the course defaults at least
    }
}

TEST_F(SceneFiles, LoadSceneFileErrors) {
    const auto error_of = [](const fs::path& p) -> Diagnostic {
        try {
            load_scene_file(p);
        } catch (const InputError& e) {
            if (!e.diagnostics().empty()) return e.diagnostics()[0];
        }
        ADD_FAILURE() << "no InputError for " << p;
        return {};
    };
    const fs::path obj = obj_dir() / "quad.obj";
    const Diagnostic ext = error_of(obj);
    EXPECT_EQ(ext.location, obj.string());
    EXPECT_EQ(ext.message, "unsupported scene format '.obj' (expected .test or .json)");
    const Diagnostic none = error_of(obj_dir() / "README");
    EXPECT_EQ(none.message, "unsupported scene format '' (expected .test or .json)");
    const Diagnostic missing = error_of(obj_dir() / "missing.json");
    EXPECT_EQ(missing.message, "cannot read file");
    const Diagnostic missing_test = error_of(obj_dir() / "missing.test");
    EXPECT_EQ(missing_test.message, "cannot read file");
}

}  // namespace
}  // namespace mist
