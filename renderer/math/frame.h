#pragma once
// Orthonormal basis around a unit vector, for warps that are defined around +z.
#include <cmath>

#include "renderer/math/vec.h"

namespace mist {

struct Frame {
    Vec3f s, t, n;

    /// Builds a frame around unit `n` (Duff et al., "Building an Orthonormal Basis, Revisited",
    /// JCGT 2017): branchless and continuous except at n.z = -1's sign flip.
    static Frame from_normal(Vec3f n) {
        const float sign = std::copysign(1.0f, n.z);
        const float a = -1.0f / (sign + n.z);
        const float b = n.x * n.y * a;
        return {{1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x},
                {b, sign + n.y * n.y * a, -n.y},
                n};
    }
    Vec3f to_world(Vec3f v) const { return s * v.x + t * v.y + n * v.z; }
    Vec3f to_local(Vec3f v) const { return {dot(v, s), dot(v, t), dot(v, n)}; }
};

}  // namespace mist
