#pragma once
// Typed access to a JSON document that records every problem as a Diagnostic located by JSON
// pointer instead of stopping at the first. Each getter returns nullopt (and records why) when
// the value is missing, of the wrong type, non-finite or out of range.
#include <charconv>
#include <cstdlib>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "formats/diagnostics.h"
#include "renderer/math/rgb.h"
#include "renderer/math/vec.h"

namespace mist {

/// A float as the shortest decimal that reads back to the same float ("2.2", not
/// "2.200000047683716"), so documents stay readable and round trips stay exact.
inline nlohmann::json json_float(float v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return nlohmann::json(std::strtod(std::string(buf, r.ptr).c_str(), nullptr));
}

class JsonReader {
  public:
    explicit JsonReader(std::vector<Diagnostic>& errors) : m_errors(errors) {}

    void error(const std::string& pointer, std::string message) {
        m_errors.push_back({pointer.empty() ? "/" : pointer, std::move(message)});
    }
    size_t error_count() const { return m_errors.size(); }

    static std::string child(const std::string& pointer, std::string_view key);
    static std::string child(const std::string& pointer, size_t index);

    /// `j` must be an object; every key must be in `allowed` ("did you mean" otherwise) and every
    /// key in `required` present. Returns false when `j` is not an object.
    bool check_object(const nlohmann::json& j, const std::string& pointer,
                      std::initializer_list<const char*> allowed,
                      std::initializer_list<const char*> required = {});

    /// A finite number in [lo, hi] (float range); nullopt when absent (and not required) or bad.
    std::optional<float> number(const nlohmann::json& obj, const std::string& pointer,
                                const char* key, float lo, float hi, bool required = false);
    std::optional<long long> integer(const nlohmann::json& obj, const std::string& pointer,
                                     const char* key, long long lo, long long hi,
                                     bool required = false);
    std::optional<std::string> string(const nlohmann::json& obj, const std::string& pointer,
                                      const char* key, bool required = false);
    std::optional<bool> boolean(const nlohmann::json& obj, const std::string& pointer,
                                const char* key);
    std::optional<Vec3f> vec3(const nlohmann::json& obj, const std::string& pointer,
                              const char* key, bool required = false);
    /// A colour: three finite numbers >= 0.
    std::optional<Rgb> rgb(const nlohmann::json& obj, const std::string& pointer, const char* key,
                           bool required = false);

    /// Element-level parsers for arrays.
    std::optional<float> as_number(const nlohmann::json& v, const std::string& pointer, float lo,
                                   float hi);
    std::optional<Vec3f> as_vec3(const nlohmann::json& v, const std::string& pointer);

  private:
    const nlohmann::json* member(const nlohmann::json& obj, const std::string& pointer,
                                 const char* key, bool required);
    std::vector<Diagnostic>& m_errors;
};

}  // namespace mist
