// Stratified sampling of the unit square for the distributed effects of whitted (Cook, Porter, Carpenter,
// "Distributed Ray Tracing", SIGGRAPH 1984): N samples, one uniformly in each cell of an nx x ny grid with
// nx ny = N, so that every cell has the same weight whatever N is (a prime N gives 1 x N strips).
#ifndef RAYSTACK_LIB_STRATIFY_GLSL
#define RAYSTACK_LIB_STRATIFY_GLSL

#include "shared/random.h"

// The largest divisor of n not above sqrt(n): the grid's column count.
uint strata_columns(uint n)
{
    uint nx = uint(sqrt(float(n)));
    while (nx > 1u && (nx * nx > n || n % nx != 0u))
        --nx;
    return max(nx, 1u);
}

// Sample i of n in its cell (cells row by row), drawing two numbers: x first, then y.
vec2 stratified_sample(uint i, uint n, uint nx, inout uint rng)
{
    uint ny = n / nx;
    float jx = rng_next(rng);
    float jy = rng_next(rng);
    return vec2((float(i % nx) + jx) / float(nx), (float(i / nx) + jy) / float(ny));
}

#endif
