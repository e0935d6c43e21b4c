#pragma once
// The surface stage: what each lane's closest-hit ray found, its hit point rebuilt as mist
// rebuilds it (barycentric point and error bound, pbrt-v4 section 6.8.6; spheres through mist's
// own sphere_hit), the geometric and shading normals turned towards the viewer, and the origin
// of the rays that leave it.
#include <embree3/rtcore.h>

#include "renderer/wavefront/kernel_tables.h"
#include "renderer/wavefront/path_lanes.h"
#include "renderer/wavefront/simd_lanes.h"
#include "renderer/wavefront/wavefront_kernel.h"

namespace mist_wavefront {

/// The lanes' hits. Lanes that are empty or missed hold clamped indices (row 0) and are masked.
struct SurfaceLanes {
    vi live;  ///< the lane holds a path (its ray was traced)
    vi hit, light_hit, surface_hit, mesh_hit, sphere_hit;  ///< surface: a mesh or a sphere
    vu prim;                                               ///< Embree's primID (2 per quad light)
    vf u, v;                                               ///< Embree's barycentrics
    vu material;
    vu i0, i1, i2;  ///< a triangle's vertices
    vf px, py, pz;  ///< the hit point
    vf ex, ey, ez;  ///< its error bound
    /// The geometric normal: Embree's or sphere_hit's, then (shading_normals) unit and towards
    /// the viewer; the shading normal; the origin of the rays that leave.
    vf gx, gy, gz;
    vf nsx, nsy, nsz;
    vf ox, oy, oz;
};

/// The hits of the rays of `rh` (traced for the lanes of `valid`, from the rays in `s`): their
/// kind, material, point and error bound, and geometric normal as Embree or sphere_hit gives it.
__attribute__((always_inline)) inline SurfaceLanes rebuild_hits(const KernelScene& sc,
                                                                const Tables& t, const Lanes& s,
                                                                const int* valid,
                                                                const RTCRayHit8& rh) {
    const vf zero = vf{}, one = splat(1.0f);
    const vu zero_u = vu{};
    SurfaceLanes h;
    h.live = ldi(valid) != 0;
    h.hit = h.live & (ldu(rh.hit.geomID) != RTC_INVALID_GEOMETRY_ID);
    const vu geom = h.hit ? ldu(rh.hit.geomID) : zero_u;
    h.prim = h.hit ? ldu(rh.hit.primID) : zero_u;
    const vi kind_code = t.geom_kind.as_int(geom);
    h.light_hit = h.hit & (kind_code == int32_t(kGeometryQuadLights));
    h.sphere_hit = h.hit & (kind_code == int32_t(kGeometrySpheres));
    h.mesh_hit = h.hit & (kind_code == int32_t(kGeometryMesh));
    h.surface_hit = h.mesh_hit | h.sphere_hit;
    const vu tri = h.mesh_hit ? vu(t.geom_triangle_offset.as_int(geom)) + h.prim : zero_u;
    h.i0 = gather(sc.triangle_vertices, tri * 3u);
    h.i1 = gather(sc.triangle_vertices, tri * 3u + 1u);
    h.i2 = gather(sc.triangle_vertices, tri * 3u + 2u);
    const vf u = h.hit ? ldf(rh.hit.u) : zero, v = h.hit ? ldf(rh.hit.v) : zero;
    h.u = u, h.v = v;
    const vf b0 = 1.0f - u - v;
    const vf x0v = gather(sc.vertex_x, h.i0), y0v = gather(sc.vertex_y, h.i0),
             z0v = gather(sc.vertex_z, h.i0);
    const vf x1v = gather(sc.vertex_x, h.i1), y1v = gather(sc.vertex_y, h.i1),
             z1v = gather(sc.vertex_z, h.i1);
    const vf x2v = gather(sc.vertex_x, h.i2), y2v = gather(sc.vertex_y, h.i2),
             z2v = gather(sc.vertex_z, h.i2);
    // Barycentric rebuild and its error bound (mist's triangle_point).
    h.px = x0v * b0 + x1v * u + x2v * v;
    h.py = y0v * b0 + y1v * u + y2v * v;
    h.pz = z0v * b0 + z1v * u + z2v * v;
    h.ex = kGamma7 * (vabs(x0v * b0) + vabs(x1v * u) + vabs(x2v * v));
    h.ey = kGamma7 * (vabs(y0v * b0) + vabs(y1v * u) + vabs(y2v * v));
    h.ez = kGamma7 * (vabs(z0v * b0) + vabs(z1v * u) + vabs(z2v * v));
    // Embree's geometric normal for triangles; spheres are rebuilt one lane at a time by
    // mist's own sphere_hit (the divergent, scalar part of this kernel).
    h.gx = h.mesh_hit ? ldf(rh.hit.Ng_x) : zero, h.gy = h.mesh_hit ? ldf(rh.hit.Ng_y) : zero,
    h.gz = h.mesh_hit ? ldf(rh.hit.Ng_z) : one;
    h.material = gather(sc.triangle_material, tri);
    if (any(h.sphere_hit)) {
        for (int k = 0; k < kLanes; ++k) {
            if (!h.sphere_hit[k]) continue;
            const float o[3] = {s.ox[k], s.oy[k], s.oz[k]};
            const float d[3] = {s.dx[k], s.dy[k], s.dz[k]};
            float p[3], e[3], n[3];
            uint32_t m = 0;
            sc.sphere_hit(sc.sphere_user, rh.hit.primID[k], o, d, rh.ray.tfar[k], p, e, n, &m);
            h.px[k] = p[0], h.py[k] = p[1], h.pz[k] = p[2];
            h.ex[k] = e[0], h.ey[k] = e[1], h.ez[k] = e[2];
            h.gx[k] = n[0], h.gy[k] = n[1], h.gz[k] = n[2];
            h.material[k] = m;
        }
    }
    return h;
}

/// The normals of the hits for rays of direction d: the shading normal from the vertex normals
/// as mist's Scene::rebuild_hit makes it (the barycentric blend, unit, on the geometric normal's
/// side; none where it is zero), both turned towards the viewer, and the origin of the rays that
/// leave, offset along the geometric normal by mist's margin times the error bound.
__attribute__((always_inline)) inline void shading_normals(const KernelScene& sc, SurfaceLanes& h,
                                                           vf dx, vf dy, vf dz) {
    const vf zero = vf{}, one = splat(1.0f);
    const vf u = h.u, v = h.v, b0 = 1.0f - u - v;
    vf gx = h.gx, gy = h.gy, gz = h.gz;
    vf nsx = zero, nsy = zero, nsz = zero;
    vi smooth = vi{};
    if (sc.vertex_normal_x && any(h.mesh_hit)) {
        const float* nxs = sc.vertex_normal_x;
        const float* nys = sc.vertex_normal_y;
        const float* nzs = sc.vertex_normal_z;
        nsx = gather(nxs, h.i0) * b0 + gather(nxs, h.i1) * u + gather(nxs, h.i2) * v;
        nsy = gather(nys, h.i0) * b0 + gather(nys, h.i1) * u + gather(nys, h.i2) * v;
        nsz = gather(nzs, h.i0) * b0 + gather(nzs, h.i1) * u + gather(nzs, h.i2) * v;
        const vf len = vsqrt(nsx * nsx + nsy * nsy + nsz * nsz);
        smooth = h.mesh_hit & (len > 0);
        const vf inv = 1.0f / vmax(len, splat(1e-30f));
        const vf orient = (nsx * gx + nsy * gy + nsz * gz) >= 0 ? inv : -inv;
        nsx *= orient, nsy *= orient, nsz *= orient;
    }
    // The geometric normal, unit, turned towards the viewer, and the shading normal with it.
    const vf ginv = 1.0f / vsqrt(vmax(gx * gx + gy * gy + gz * gz, splat(1e-30f)));
    const vf side = (gx * dx + gy * dy + gz * dz) > 0 ? -ginv : ginv;
    gx *= side, gy *= side, gz *= side;
    if (any(smooth)) {
        const vf flip = side < 0 ? splat(-1.0f) : one;
        nsx *= flip, nsy *= flip, nsz *= flip;
        // mist's make_shading_point: an interpolated normal that faces away from the viewer
        // (near silhouettes) is replaced by the geometric one.
        smooth &= (nsx * dx + nsy * dy + nsz * dz) < 0;
    }
    h.nsx = smooth ? nsx : gx, h.nsy = smooth ? nsy : gy, h.nsz = smooth ? nsz : gz;
    h.gx = gx, h.gy = gy, h.gz = gz;
    const vf offset = kSpawnErrorMargin * (vabs(gx) * h.ex + vabs(gy) * h.ey + vabs(gz) * h.ez);
    h.ox = h.px + gx * offset, h.oy = h.py + gy * offset, h.oz = h.pz + gz * offset;
}

}  // namespace mist_wavefront
