#pragma once
// Small vector types: plain aggregates with the operators the renderer needs.
#include <cmath>

namespace mist {

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 0.31830988618379067154f;
inline constexpr float kInv2Pi = 0.15915494309189533577f;

struct Vec2f {
    float x = 0, y = 0;
};

struct Vec3f {
    float x = 0, y = 0, z = 0;

    constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    constexpr float& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
};

constexpr Vec3f operator+(Vec3f a, Vec3f b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
constexpr Vec3f operator-(Vec3f a, Vec3f b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
constexpr Vec3f operator-(Vec3f a) {
    return {-a.x, -a.y, -a.z};
}
constexpr Vec3f operator*(Vec3f a, float s) {
    return {a.x * s, a.y * s, a.z * s};
}
constexpr Vec3f operator*(float s, Vec3f a) {
    return {a.x * s, a.y * s, a.z * s};
}
constexpr Vec3f operator/(Vec3f a, float s) {
    return a * (1.0f / s);
}
constexpr Vec3f& operator+=(Vec3f& a, Vec3f b) {
    return a = a + b;
}
constexpr Vec3f& operator-=(Vec3f& a, Vec3f b) {
    return a = a - b;
}
constexpr Vec3f& operator*=(Vec3f& a, float s) {
    return a = a * s;
}
constexpr bool operator==(Vec3f a, Vec3f b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
}

constexpr float dot(Vec3f a, Vec3f b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
constexpr Vec3f cross(Vec3f a, Vec3f b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline float length(Vec3f a) {
    return std::sqrt(dot(a, a));
}
inline Vec3f normalize(Vec3f a) {
    return a / length(a);
}
constexpr float abs_dot(Vec3f a, Vec3f b) {
    const float d = dot(a, b);
    return d < 0 ? -d : d;
}
constexpr Vec3f abs(Vec3f a) {
    return {a.x < 0 ? -a.x : a.x, a.y < 0 ? -a.y : a.y, a.z < 0 ? -a.z : a.z};
}
constexpr float max_component(Vec3f a) {
    const float m = a.x > a.y ? a.x : a.y;
    return m > a.z ? m : a.z;
}
inline bool is_finite(Vec3f a) {
    return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z);
}

/// Mirror reflection of `v` (pointing away from the surface) about the unit normal `n`.
constexpr Vec3f reflect(Vec3f v, Vec3f n) {
    return 2.0f * dot(v, n) * n - v;
}

}  // namespace mist
