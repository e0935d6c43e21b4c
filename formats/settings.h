#pragma once
// The sampling settings: one table of keys shared by `mist render --set key=value`, the .test
// reader, the JSON settings object and the HTTP API. Every key is optional; the defaults
// are those of mist::RenderSettings (renderer/render_settings.h), listed by `settings_to_json`.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "formats/diagnostics.h"
#include "renderer/render_settings.h"

namespace mist {

/// The JSON type a setting takes: a name from a list, an integer, a number, or a boolean.
enum class SettingKind : uint8_t { Choice, Integer, Number, Bool };

/// One `key=value` assignment and where it was written (a .test line, a CLI argument).
struct SettingAssignment {
    std::string key;
    std::string value;
    std::string location;
};

/// Applies one assignment. Returns an error message ("unknown setting 'sp'; did you mean
/// 'spp'?", "spp: expected an integer >= 1, got 'x'") or nullopt on success.
std::optional<std::string> apply_setting(RenderSettings& settings, std::string_view key,
                                         std::string_view value);

/// Applies all assignments in order; throws InputError listing every bad one.
void apply_settings(RenderSettings& settings, const std::vector<SettingAssignment>& assignments);

/// Parses "key=value" (a CLI --set argument).
std::optional<SettingAssignment> parse_assignment(std::string_view text, std::string location);

/// The kind of `key`, or nullopt for an unknown key.
std::optional<SettingKind> setting_kind(std::string_view key);

/// Converts a JSON settings object into assignments (located by JSON pointer, `pointer` being
/// the object's own, e.g. "/settings"). Wrong types, unknown keys and bad values are appended to
/// `errors` (all of them, not just the first).
std::vector<SettingAssignment> settings_from_json(const nlohmann::json& object,
                                                  const std::string& pointer,
                                                  std::vector<Diagnostic>& errors);

/// Escapes one JSON pointer reference token (RFC 6901: "~" -> "~0", "/" -> "~1").
std::string json_pointer_escape(std::string_view token);

/// Every key with its current value, defaults included (for --stats and job records).
nlohmann::json settings_to_json(const RenderSettings& settings);

/// Names of all keys, in documentation order.
const std::vector<std::string>& setting_keys();

/// The closest known name to `name` by edit distance, if it is close enough to be a typo.
std::optional<std::string> closest_name(std::string_view name,
                                        const std::vector<std::string>& names);

}  // namespace mist
