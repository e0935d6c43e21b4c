#include "formats/json_reader.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "formats/settings.h"

namespace mist {
namespace {

std::string describe(const nlohmann::json& v) {
    std::string s = v.dump();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return s;
}

}  // namespace

std::string JsonReader::child(const std::string& pointer, std::string_view key) {
    return pointer + "/" + json_pointer_escape(key);
}

std::string JsonReader::child(const std::string& pointer, size_t index) {
    return pointer + "/" + std::to_string(index);
}

bool JsonReader::check_object(const nlohmann::json& j, const std::string& pointer,
                              std::initializer_list<const char*> allowed,
                              std::initializer_list<const char*> required) {
    if (!j.is_object()) {
        error(pointer, "must be an object, got " + describe(j));
        return false;
    }
    std::vector<std::string> names(allowed.begin(), allowed.end());
    for (const auto& [key, value] : j.items()) {
        if (std::find(names.begin(), names.end(), key) != names.end()) continue;
        std::string msg = "unknown key '" + key + "'";
        if (auto near = closest_name(key, names)) msg += "; did you mean '" + *near + "'?";
        error(child(pointer, key), msg);
    }
    for (const char* r : required)
        if (!j.contains(r)) error(child(pointer, r), "is required");
    return true;
}

const nlohmann::json* JsonReader::member(const nlohmann::json& obj, const std::string& pointer,
                                         const char* key, bool required) {
    if (!obj.is_object()) return nullptr;
    const auto it = obj.find(key);
    if (it == obj.end()) {
        if (required) error(child(pointer, key), "is required");
        return nullptr;
    }
    return &*it;
}

std::optional<float> JsonReader::as_number(const nlohmann::json& v, const std::string& pointer,
                                           float lo, float hi) {
    if (!v.is_number()) {
        error(pointer, "must be a number, got " + describe(v));
        return std::nullopt;
    }
    const double d = v.get<double>();
    if (!std::isfinite(d) || std::abs(d) > double(FLT_MAX)) {
        error(pointer, "must be a finite number, got " + describe(v));
        return std::nullopt;
    }
    if (d < lo) {
        error(pointer, "must be >= " + nlohmann::json(lo).dump() + ", got " + describe(v));
        return std::nullopt;
    }
    if (d > hi) {
        error(pointer, "must be <= " + nlohmann::json(hi).dump() + ", got " + describe(v));
        return std::nullopt;
    }
    return float(d);
}

std::optional<Vec3f> JsonReader::as_vec3(const nlohmann::json& v, const std::string& pointer) {
    if (!v.is_array() || v.size() != 3) {
        error(pointer, "must be an array of 3 numbers, got " + describe(v));
        return std::nullopt;
    }
    Vec3f out;
    bool ok = true;
    for (size_t i = 0; i < 3; ++i) {
        const auto x = as_number(v[i], child(pointer, i), -FLT_MAX, FLT_MAX);
        if (x) out[int(i)] = *x;
        ok = ok && x.has_value();
    }
    return ok ? std::optional<Vec3f>(out) : std::nullopt;
}

std::optional<float> JsonReader::number(const nlohmann::json& obj, const std::string& pointer,
                                        const char* key, float lo, float hi, bool required) {
    const nlohmann::json* v = member(obj, pointer, key, required);
    return v ? as_number(*v, child(pointer, key), lo, hi) : std::nullopt;
}

std::optional<long long> JsonReader::integer(const nlohmann::json& obj, const std::string& pointer,
                                             const char* key, long long lo, long long hi,
                                             bool required) {
    const nlohmann::json* v = member(obj, pointer, key, required);
    if (!v) return std::nullopt;
    if (!v->is_number_integer()) {
        error(child(pointer, key), "must be an integer, got " + describe(*v));
        return std::nullopt;
    }
    const long long x = v->is_number_unsigned() && v->get<unsigned long long>() > (1ull << 62)
                            ? hi + 1
                            : v->get<long long>();
    if (x < lo || x > hi) {
        error(child(pointer, key), "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                       "], got " + describe(*v));
        return std::nullopt;
    }
    return x;
}

std::optional<std::string> JsonReader::string(const nlohmann::json& obj, const std::string& pointer,
                                              const char* key, bool required) {
    const nlohmann::json* v = member(obj, pointer, key, required);
    if (!v) return std::nullopt;
    if (!v->is_string()) {
        error(child(pointer, key), "must be a string, got " + describe(*v));
        return std::nullopt;
    }
    return v->get<std::string>();
}

std::optional<bool> JsonReader::boolean(const nlohmann::json& obj, const std::string& pointer,
                                        const char* key) {
    const nlohmann::json* v = member(obj, pointer, key, false);
    if (!v) return std::nullopt;
    if (!v->is_boolean()) {
        error(child(pointer, key), "must be true or false, got " + describe(*v));
        return std::nullopt;
    }
    return v->get<bool>();
}

std::optional<Vec3f> JsonReader::vec3(const nlohmann::json& obj, const std::string& pointer,
                                      const char* key, bool required) {
    const nlohmann::json* v = member(obj, pointer, key, required);
    return v ? as_vec3(*v, child(pointer, key)) : std::nullopt;
}

std::optional<Rgb> JsonReader::rgb(const nlohmann::json& obj, const std::string& pointer,
                                   const char* key, bool required) {
    const nlohmann::json* v = member(obj, pointer, key, required);
    if (!v) return std::nullopt;
    const std::string p = child(pointer, key);
    if (!v->is_array() || v->size() != 3) {
        error(p, "must be an array of 3 numbers (r, g, b), got " + describe(*v));
        return std::nullopt;
    }
    Rgb out;
    bool ok = true;
    for (size_t i = 0; i < 3; ++i) {
        const auto x = as_number((*v)[i], child(p, i), 0.0f, FLT_MAX);
        if (x) out[int(i)] = *x;
        ok = ok && x.has_value();
    }
    return ok ? std::optional<Rgb>(out) : std::nullopt;
}

}  // namespace mist
