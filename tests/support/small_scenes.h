#pragma once
// Small .test scenes shared by tests: cheap to render, but every part of the path tracer runs.
#include <string>

namespace mist::test {

/// A diffuse floor and back wall, a sphere and a quad light, at `width` x `height`, with
/// `settings` (course commands such as "integrator pathtracer\nmaxdepth 3\n") before the
/// geometry.
inline std::string small_box_test(int width, int height, const std::string& settings) {
    return "size " + std::to_string(width) + " " + std::to_string(height) +
           "\ncamera 0 1 3 0 1 0 0 1 0 45\n" + settings + R"(maxverts 4
vertex -1 -1 0
vertex 1 -1 0
vertex 1 1 0
vertex -1 1 0
quadLight -0.25 1.99 -0.25 0 0 0.5 0.5 0 0 10 10 10
diffuse 0.7 0.7 0.7
pushTransform
translate 0 0 -1
tri 0 1 2
tri 0 2 3
popTransform
pushTransform
rotate 1 0 0 -90
tri 0 1 2
tri 0 2 3
popTransform
sphere 0 0.4 0 0.3
)";
}

/// A room's six vertices, for tests that give it their own materials: a floor (y = 0, x in
/// [-3, 3], z in [-1, 3]; triangles 0 2 1 and 0 3 2) and a back wall (z = -1, up to y = 3;
/// triangles 0 1 5 and 0 5 4).
inline std::string floor_and_back_wall_vertices() {
    return R"(vertex -3 0 -1
vertex 3 0 -1
vertex 3 0 3
vertex -3 0 3
vertex -3 3 -1
vertex 3 3 -1
)";
}

}  // namespace mist::test
