#pragma once
// FTZ/DAZ for the current thread. MXCSR is per thread, so every render thread opens one of these
// (Embree doc/src/api.md: denormals slow traversal down by orders of magnitude). The previous
// mode is restored on exit so that a caller's thread is left as it was.
#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#define MIST_HAS_MXCSR 1
#endif

namespace mist {

class FtzDazScope {
  public:
    FtzDazScope() {
#ifdef MIST_HAS_MXCSR
        m_saved = _mm_getcsr();
        // Bit 15: flush-to-zero, bit 6: denormals-are-zero.
        _mm_setcsr(m_saved | 0x8040u);
#endif
    }
    ~FtzDazScope() {
#ifdef MIST_HAS_MXCSR
        _mm_setcsr(m_saved);
#endif
    }
    FtzDazScope(const FtzDazScope&) = delete;
    FtzDazScope& operator=(const FtzDazScope&) = delete;

  private:
    unsigned m_saved = 0;
};

}  // namespace mist
