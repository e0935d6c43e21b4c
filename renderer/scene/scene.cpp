#include "renderer/scene/scene.h"

#include "renderer/math/float_error.h"
#include "renderer/util/check.h"

namespace mist {

Scene::~Scene() {
    if (m_rtc) rtcReleaseScene(m_rtc);
}

namespace {

/// The hit point and its error bound from barycentrics (u, v) on triangle p0 p1 p2.
void triangle_point(Vec3f p0, Vec3f p1, Vec3f p2, float u, float v, SurfaceHit& hit) {
    // Barycentric rebuild of the hit point (Waechter & Binder 2019: keeps the error of the point
    // small and independent of the ray's length).
    const float b0 = 1.0f - u - v;
    hit.p = p0 * b0 + p1 * u + p2 * v;
    // Any affine combination of the corners lies in their plane, so only the rounding of the
    // sum moves the point off it (pbrt-v4 eq. 6.31; gamma_7 also covers b0 not summing to 1).
    hit.p_error = gamma_bound(7) * (abs(p0 * b0) + abs(p1 * u) + abs(p2 * v));
}

}  // namespace

bool Scene::intersect(const Ray& ray, SurfaceHit& hit, TraceCounters& counters,
                      bool coherent) const {
    ++counters.rays;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags =
        coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    RTCRayHit rh;
    rh.ray = to_rtc(ray);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    if (counters.log) [[unlikely]]
        counters.log->add(rh.ray,
                          coherent ? LoggedRayKind::ClosestCoherent : LoggedRayKind::Closest);
    rtcIntersect1(m_rtc, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;

    rebuild_hit(ray, rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v, rh.ray.tfar, hit);
    return true;
}

void Scene::intersect_packet(const Ray* rays, int count, SurfaceHit* hits, bool* found,
                             TraceCounters& counters) const {
    MIST_DCHECK(count >= 1 && count <= kPacketSize);
    counters.rays += uint64_t(count);
    RTCRay packet[kPacketSize];
    for (int i = 0; i < count; ++i) {
        packet[i] = to_rtc(rays[i]);
        if (counters.log) [[unlikely]]
            counters.log->add(packet[i],
                              i == 0 ? LoggedRayKind::PacketStart : LoggedRayKind::PacketLane);
    }
    alignas(32) RTCRayHit8 rh;
    intersect_packet8(m_rtc, packet, count, rh);
    for (int i = 0; i < count; ++i) {
        found[i] = rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
        if (found[i])
            rebuild_hit(rays[i], rh.hit.geomID[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i],
                        rh.ray.tfar[i], hits[i]);
    }
}

void Scene::rebuild_hit(const Ray& ray, uint32_t geom_id, uint32_t prim, float u, float v, float t,
                        SurfaceHit& hit) const {
    hit.t = t;
    hit.light = -1;
    const GeometryRecord& g = geometries[geom_id];
    switch (g.kind) {
        case GeometryKind::Mesh: {
            const MeshData& m = meshes[g.index];
            const auto& tri = m.triangles[prim];
            triangle_point(m.positions[tri[0]], m.positions[tri[1]], m.positions[tri[2]], u, v,
                           hit);
            hit.ng = m.face_normals[prim];
            hit.ns = hit.ng;
            if (!m.normals.empty()) {
                const Vec3f n = m.normals[tri[0]] * (1.0f - u - v) + m.normals[tri[1]] * u +
                                m.normals[tri[2]] * v;
                const float len = length(n);
                if (len > 0) hit.ns = dot(n, hit.ng) >= 0 ? n / len : -n / len;
            }
            hit.material = m.triangle_materials[prim];
            break;
        }
        case GeometryKind::Spheres:
            sphere_hit(spheres[prim], ray, t, hit);
            break;
        case GeometryKind::QuadLights: {
            const uint32_t k = prim / 2;
            const QuadLight& q = lights[k].quad;
            const Vec3f a = q.corner, b = q.corner + q.edge_ab,
                        c = q.corner + q.edge_ab + q.edge_ac, d = q.corner + q.edge_ac;
            if (prim % 2 == 0) {
                triangle_point(a, b, c, u, v, hit);
            } else {
                triangle_point(a, c, d, u, v, hit);
            }
            hit.ng = q.normal;
            hit.ns = q.normal;
            hit.material = light_surface_material;
            hit.light = int32_t(k);
            break;
        }
    }
}

bool Scene::occluded(const Ray& ray, TraceCounters& counters) const {
    ++counters.rays;
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    RTCRay r = to_rtc(ray);
    if (counters.log) [[unlikely]]
        counters.log->add(r, LoggedRayKind::Occlusion);
    rtcOccluded1(m_rtc, &context, &r);
    return r.tfar < 0;
}

}  // namespace mist
