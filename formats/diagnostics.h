#pragma once
// Located errors in user input. Readers collect every Diagnostic they can in one pass and then
// throw one InputError; entry points (CLI commands, HTTP routes) catch it at their boundary.
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mist {

struct Diagnostic {
    std::string location;  ///< "file:line" or a JSON pointer; may be empty
    std::string message;

    std::string to_string() const { return location.empty() ? message : location + ": " + message; }
};

class InputError : public std::runtime_error {
  public:
    explicit InputError(std::vector<Diagnostic> diagnostics)
        : std::runtime_error(join(diagnostics)), m_diagnostics(std::move(diagnostics)) {}
    InputError(std::string location, std::string message)
        : InputError(std::vector<Diagnostic>{{std::move(location), std::move(message)}}) {}

    const std::vector<Diagnostic>& diagnostics() const { return m_diagnostics; }

  private:
    static std::string join(const std::vector<Diagnostic>& ds) {
        std::string s;
        for (const auto& d : ds) {
            if (!s.empty()) s += '\n';
            s += d.to_string();
        }
        return s;
    }
    std::vector<Diagnostic> m_diagnostics;
};

}  // namespace mist
