#pragma once
// The 8 lanes' path state, the tile's samples in mist's order, and the start of a sample in a
// lane (path regeneration): its random numbers, its camera ray, an empty path.
#include "renderer/wavefront/lane_random.h"
#include "renderer/wavefront/simd_lanes.h"
#include "renderer/wavefront/wavefront_kernel.h"

namespace mist_wavefront {

/// The lanes' path state, structure of arrays.
struct Lanes {
    alignas(32) float ox[kLanes], oy[kLanes], oz[kLanes];
    alignas(32) float dx[kLanes], dy[kLanes], dz[kLanes];
    alignas(32) float beta_r[kLanes], beta_g[kLanes], beta_b[kLanes];
    alignas(32) float l_r[kLanes], l_g[kLanes], l_b[kLanes];
    /// Technique AOVs (only with TileFilms::nee): the radiance found by NEE and by bounces.
    alignas(32) float nee_r[kLanes], nee_g[kLanes], nee_b[kLanes];
    alignas(32) float bsdf_r[kLanes], bsdf_g[kLanes], bsdf_b[kLanes];
    alignas(32) uint32_t key[kLanes];  ///< SampleNumbers::key
    alignas(32) uint32_t rev[kLanes];  ///< SampleNumbers::rev
    alignas(32) uint32_t dim[kLanes];  ///< next dimension
    alignas(32) int depth[kLanes];
    alignas(32) int pixel[kLanes];  ///< image index (y * width + x); -1: lane empty
    alignas(32) int slot[kLanes];   ///< index in the tile's film
    alignas(32) uint32_t sample[kLanes];
    alignas(32) int camera[kLanes];      ///< 1 while the lane's ray is its camera ray
    alignas(32) float prev_pdf[kLanes];  ///< solid-angle pdf of the direction that led here
    alignas(32) float prev_x[kLanes], prev_y[kLanes], prev_z[kLanes];  ///< the vertex it left
};

/// The tile's samples in the order mist's tile loop takes them (pixel-major, sample-minor),
/// skipping pixels that are not active: counters, not divisions.
class SampleCursor {
  public:
    explicit SampleCursor(const TileRequest& r) : m_r(r), m_x(r.x0), m_y(r.y0) {
        m_done = r.sample_count == 0 || r.x1 <= r.x0 || r.y1 <= r.y0;
        skip_inactive();
    }
    bool done() const { return m_done; }
    int x() const { return m_x; }
    int y() const { return m_y; }
    int slot() const { return m_slot; }  ///< index in the tile's film
    uint32_t sample() const { return m_r.first_sample + m_index; }
    void advance() {
        if (++m_index < m_r.sample_count) return;
        m_index = 0;
        next_pixel();
        skip_inactive();
    }

  private:
    void next_pixel() {
        ++m_slot;
        if (++m_x < m_r.x1) return;
        m_x = m_r.x0;
        m_done = ++m_y >= m_r.y1;
    }
    void skip_inactive() {
        while (!m_done && m_r.active &&
               !m_r.active[size_t(m_y - m_r.active_y0) * size_t(m_r.active_width) +
                           size_t(m_x - m_r.active_x0)])
            next_pixel();
    }

    const TileRequest& m_r;
    int m_x, m_y, m_slot = 0;
    uint32_t m_index = 0;
    bool m_done = false;
};

/// Starts the samples that the regeneration gave the `fresh` lanes (their pixel, slot and
/// sample set, and their pixel's coordinates in px, py): the sample's key, its camera ray
/// (mist's Camera::generate_ray, jittered by dimensions 0 and 1), an empty path.
inline void start_samples(const KernelScene& sc, Lanes& s, vi fresh, vf px, vf py) {
    const vu pixel = ldu(reinterpret_cast<const unsigned*>(s.pixel)), sample = ldu(s.sample);
    const SampleNumbers rn = numbers_for(sc, pixel, sample);
    const vi centre = sc.centered_first_sample ? sample == 0u : vi{};
    vf jx, jy;
    rn.get2(vu{}, jx, jy);
    const vf x = px + (centre ? splat(0.5f) : jx);
    const vf y = py + (centre ? splat(0.5f) : jy);
    const float half_w = 0.5f * float(sc.width), half_h = 0.5f * float(sc.height);
    const vf a = sc.tan_half_x * (x - half_w) / half_w;
    const vf b = sc.tan_half_y * (half_h - y) / half_h;
    const vf dx = sc.cam_u[0] * a + sc.cam_v[0] * b - sc.cam_w[0];
    const vf dy = sc.cam_u[1] * a + sc.cam_v[1] * b - sc.cam_w[1];
    const vf dz = sc.cam_u[2] * a + sc.cam_v[2] * b - sc.cam_w[2];
    const vf inv = 1.0f / vsqrt(dx * dx + dy * dy + dz * dz);
    const vf zero = vf{}, one = splat(1.0f);
    st(s.key, fresh ? rn.key : ldu(s.key));
    st(s.rev, fresh ? rn.rev : ldu(s.rev));
    st(s.dim, fresh ? vu{} + 2u : ldu(s.dim));
    st(s.ox, fresh ? splat(sc.eye[0]) : ldf(s.ox));
    st(s.oy, fresh ? splat(sc.eye[1]) : ldf(s.oy));
    st(s.oz, fresh ? splat(sc.eye[2]) : ldf(s.oz));
    st(s.dx, fresh ? dx * inv : ldf(s.dx));
    st(s.dy, fresh ? dy * inv : ldf(s.dy));
    st(s.dz, fresh ? dz * inv : ldf(s.dz));
    float* const starts_at_one[] = {s.beta_r, s.beta_g, s.beta_b};
    for (float* f : starts_at_one) st(f, fresh ? one : ldf(f));
    float* const starts_at_zero[] = {s.l_r,    s.l_g,    s.l_b,   s.prev_pdf, s.prev_x,
                                     s.prev_y, s.prev_z, s.nee_r, s.nee_g,    s.nee_b,
                                     s.bsdf_r, s.bsdf_g, s.bsdf_b};
    for (float* f : starts_at_zero) st(f, fresh ? zero : ldf(f));
    st(s.depth, fresh ? vi{} : ldi(s.depth));
    st(s.camera, fresh ? vi{} + 1 : ldi(s.camera));
}

/// Regeneration: each empty lane takes the tile's next sample from `cursor`, and the lanes
/// that took one start it (start_samples). Returns how many lanes hold a path.
__attribute__((always_inline)) inline int regenerate(const KernelScene& sc, Lanes& s,
                                                     SampleCursor& cursor) {
    int active = 0;
    alignas(32) int fresh[kLanes];
    alignas(32) float fresh_x[kLanes], fresh_y[kLanes];
    for (int k = 0; k < kLanes; ++k) {
        fresh[k] = 0;
        if (s.pixel[k] < 0 && !cursor.done()) {
            fresh[k] = -1;
            fresh_x[k] = float(cursor.x()), fresh_y[k] = float(cursor.y());
            s.pixel[k] = cursor.y() * sc.width + cursor.x();
            s.slot[k] = cursor.slot();
            s.sample[k] = cursor.sample();
            cursor.advance();
        }
        active += s.pixel[k] >= 0;
    }
    if (active == 0) return 0;
    const vi fresh_lanes = ldi(fresh);
    if (any(fresh_lanes)) start_samples(sc, s, fresh_lanes, ldf(fresh_x), ldf(fresh_y));
    return active;
}

}  // namespace mist_wavefront
