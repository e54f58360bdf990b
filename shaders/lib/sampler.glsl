// Where a sample's random numbers come from. Every integrator draws the pixel position and the lens point
// through a Sampler; the path tracer draws all of a path's numbers through it, each 2D draw with a fixed
// dimension number (path.comp's layout), so that with FrameParams RS_FRAME_LOW_DISCREPANCY set those
// come from the Owen-scrambled Sobol sampler (shared/sobol_sampler.h) instead of independent numbers.
// Only an integrator that numbers its dimensions defines RS_INTEGRATOR_NUMBERS_DIMENSIONS (before its
// includes); the others keep the independent stream in draw order, the one the CPU references replay.
#ifndef RAYSTACK_LIB_SAMPLER_GLSL
#define RAYSTACK_LIB_SAMPLER_GLSL

#include "lib/bindings.glsl"
#include "shared/random.h"
#include "shared/sobol_sampler.h"

// The dimensions every integrator shares.
const uint RS_DIMENSION_PIXEL = 0u; // the position in the pixel (box filter)
const uint RS_DIMENSION_LENS = 1u;  // the point on the thin lens
const uint RS_DIMENSIONS_CAMERA = 2u;

struct Sampler {
    uint rng;           // the independent stream (shared/random.h)
    SobolSampler sobol; // the low-discrepancy one
};

bool sampler_low_discrepancy()
{
#ifdef RS_INTEGRATOR_NUMBERS_DIMENSIONS
    return (frame.options.y & RS_FRAME_LOW_DISCREPANCY) != 0u;
#else
    return false;
#endif
}

Sampler sampler_start(uint pixel_index, uint sample_index)
{
    Sampler s;
    s.rng = rng_start(pixel_index, sample_index, frame.options.x);
    s.sobol = sobol_start(pixel_index, sample_index, frame.options.x);
    return s;
}

// A point uniform in [0,1)^2: dimension `dimension` of the sample's low-discrepancy point, or the next two
// independent numbers.
vec2 sampler_2d(inout Sampler s, uint dimension)
{
    if (sampler_low_discrepancy())
        return sobol_2d(s.sobol, dimension);
    float x = rng_next(s.rng);
    float y = rng_next(s.rng);
    return vec2(x, y);
}

#endif
