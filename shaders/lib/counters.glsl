// Statistics kept in RenderCounters: 64-bit sums from 32-bit atomics, the carry added to the high word.
#ifndef RAYSTACK_LIB_COUNTERS_GLSL
#define RAYSTACK_LIB_COUNTERS_GLSL

#include "lib/bindings.glsl"

void count_rays(uint n)
{
    uint before = atomicAdd(counters.rays.x, n);
    if (before + n < before)
        atomicAdd(counters.rays.y, 1u);
}

// NaN or infinite radiance is dropped and counted rather than accumulated.
bool is_finite(vec3 v) { return !any(isnan(v)) && !any(isinf(v)); }

#endif
