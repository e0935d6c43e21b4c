#include <cstdio>
#include <exception>

#include "app/commands/commands.h"
#include "formats/diagnostics.h"

namespace mist::cli {

int run_guarded(const std::function<int()>& body) {
    try {
        return body();
    } catch (const InputError& e) {
        for (const Diagnostic& d : e.diagnostics())
            std::fprintf(stderr, "mist: %s\n", d.to_string().c_str());
        return kBadInput;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mist: %s\n", e.what());
        return kFailure;
    }
}

}  // namespace mist::cli
