#pragma once
// Invariant checks for mist's own bugs (never for bad user input, which is reported as a
// diagnostic by formats/). MIST_CHECK is always on; MIST_DCHECK only in debug builds, so it may sit
// inside the sample loop.
#include <cstdio>
#include <cstdlib>

namespace mist::detail {
[[noreturn]] inline void check_failed(const char* expr, const char* file, int line) {
    std::fprintf(stderr, "mist: internal check failed: %s at %s:%d\n", expr, file, line);
    std::abort();
}
}  // namespace mist::detail

#define MIST_CHECK(expr) \
    ((expr) ? static_cast<void>(0) : ::mist::detail::check_failed(#expr, __FILE__, __LINE__))

#ifdef NDEBUG
#define MIST_DCHECK(expr) static_cast<void>(0)
#else
#define MIST_DCHECK(expr) MIST_CHECK(expr)
#endif
