#pragma once
// Linear RGB radiance / reflectance triple.
#include <cmath>

namespace mist {

struct Rgb {
    float r = 0, g = 0, b = 0;

    constexpr float operator[](int i) const { return i == 0 ? r : (i == 1 ? g : b); }
    constexpr float& operator[](int i) { return i == 0 ? r : (i == 1 ? g : b); }
};

constexpr Rgb operator+(Rgb a, Rgb b) {
    return {a.r + b.r, a.g + b.g, a.b + b.b};
}
constexpr Rgb operator-(Rgb a, Rgb b) {
    return {a.r - b.r, a.g - b.g, a.b - b.b};
}
constexpr Rgb operator*(Rgb a, Rgb b) {
    return {a.r * b.r, a.g * b.g, a.b * b.b};
}
constexpr Rgb operator*(Rgb a, float s) {
    return {a.r * s, a.g * s, a.b * s};
}
constexpr Rgb operator*(float s, Rgb a) {
    return {a.r * s, a.g * s, a.b * s};
}
constexpr Rgb operator/(Rgb a, float s) {
    return a * (1.0f / s);
}
constexpr Rgb& operator+=(Rgb& a, Rgb b) {
    return a = a + b;
}
constexpr Rgb& operator*=(Rgb& a, Rgb b) {
    return a = a * b;
}
constexpr Rgb& operator*=(Rgb& a, float s) {
    return a = a * s;
}
constexpr bool operator==(Rgb a, Rgb b) {
    return a.r == b.r && a.g == b.g && a.b == b.b;
}

constexpr bool is_black(Rgb a) {
    return a.r == 0 && a.g == 0 && a.b == 0;
}
constexpr float max_component(Rgb a) {
    const float m = a.r > a.g ? a.r : a.g;
    return m > a.b ? m : a.b;
}
constexpr float average(Rgb a) {
    return (a.r + a.g + a.b) * (1.0f / 3.0f);
}
/// Rec. 709 luminance, used for light power.
constexpr float luminance(Rgb a) {
    return 0.2126f * a.r + 0.7152f * a.g + 0.0722f * a.b;
}

}  // namespace mist
