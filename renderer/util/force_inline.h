#pragma once
// For the small helpers of the path loop (ray spawning and checks, light samples) that GCC
// leaves as calls inside the large specialised kernels: measured in a perf profile of the
// Cornell box at 3-8 % of the render time each, call overhead and all.
#define MIST_FORCE_INLINE [[gnu::always_inline]] inline
