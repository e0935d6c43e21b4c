#pragma once
// Every error the API answers has one shape: {"error": {"code", "message", "path"?, "details"?}}.
#include <httplib.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "formats/diagnostics.h"

namespace mist::server {

void send_json(httplib::Response& res, int status, const nlohmann::json& body);

/// `details` lists every located problem when there is more than one.
void send_error(httplib::Response& res, int status, const std::string& code,
                const std::string& message, const std::string& path = "",
                const std::vector<Diagnostic>& details = {});

/// 422 for a submission whose scene or settings are invalid: the first problem as path and
/// message, all of them as details.
void send_input_error(httplib::Response& res, const InputError& e, int status = 422,
                      const std::string& code = "invalid_request");

}  // namespace mist::server
