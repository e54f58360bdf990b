// Random numbers shared by the shaders and the CPU reference, so both draw the same samples.
//
// Each (pixel, sample index, seed) triple starts its own stream: the state is a hash of the three, so a
// sample's random numbers do not depend on how samples were batched into dispatches. The hash is PCG's
// output permutation used as a hash, "pcg" in Jarzynski and Olano, "Hash Functions for GPU Rendering",
// JCGT 9(3), 2020, which passes TestU01's BigCrush in that role.
#ifndef RAYSTACK_SHADERS_SHARED_RANDOM_H
#define RAYSTACK_SHADERS_SHARED_RANDOM_H

#include "shared/lang.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

RS_FN uint pcg_hash(uint v)
{
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

RS_FN uint rng_start(uint pixel_index, uint sample_index, uint seed)
{
    return pcg_hash(pixel_index ^ pcg_hash(sample_index ^ pcg_hash(seed)));
}

// Uniform in [0, 1): the top 24 bits of the next state, so every value is exactly representable.
RS_FN float rng_next(RS_INOUT(uint) state)
{
    state = pcg_hash(state);
    return float(state >> 8u) * (1.0f / 16777216.0f);
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
