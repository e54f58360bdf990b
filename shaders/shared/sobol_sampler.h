// Low-discrepancy samples for the path tracer: Owen-scrambled Sobol points, padded two dimensions at a time,
// after Burley, "Practical Hash-based Owen Scrambling", JCGT 9(4), 2020.
//
// Every 2D sample a path draws (the pixel position, the lens, at each vertex the point on an emitter, the
// BSDF's direction, ...) has a fixed dimension number. Dimension d of a pixel's samples is the (0,2)-sequence
// made of Sobol's first two dimensions, Owen-scrambled per axis and with the sample index shuffled by a
// nested uniform scramble, all seeded by a hash of (pixel, seed, d):
// - the first 2^k samples of a pixel are a (0,k,2)-net in each dimension: one point in every elementary
//   interval of area 2^-k, so that smooth 2D integrands converge faster than with independent numbers;
// - different dimensions, and different pixels, are scrambled and shuffled independently (the padding), so
//   that there is no correlation between them;
// - a scrambled point is uniform on [0,1)^2, so the estimator stays unbiased.
// It needs no sample count in advance: progressive rendering keeps the net property at every power of two.
#ifndef RAYSTACK_SHADERS_SHARED_SOBOL_SAMPLER_H
#define RAYSTACK_SHADERS_SHARED_SOBOL_SAMPLER_H

#include "shared/lang.h"
#include "shared/random.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// A pixel's sample: what the hash of every dimension's scramble starts from.
struct SobolSampler {
    uint pixel_seed; // a hash of the pixel and the frame's seed, the same for all of the pixel's samples
    uint index;      // the sample's index in the pixel's sequence
};

RS_FN SobolSampler sobol_start(uint pixel_index, uint sample_index, uint seed)
{
    SobolSampler s;
    s.pixel_seed = pcg_hash(pixel_index ^ pcg_hash(seed ^ 0x5bd1e995u));
    s.index = sample_index;
    return s;
}

// Laine and Karras' hash-based Owen scramble of bits in reversed order (Burley 2020, listing 2): each bit is
// flipped by a function of the bits below it only, so applied to a reversed fraction it flips digit i by a
// hash of the digits before it, which is what Owen's nested scrambling asks (a random permutation of each
// elementary interval's halves).
RS_FN uint laine_karras_permutation(uint x, uint seed)
{
    x += seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

// Owen scrambling of a 32-bit fraction (digit 1 in the top bit).
RS_FN uint owen_scramble(uint fraction, uint seed)
{
    return bitfieldReverse(laine_karras_permutation(bitfieldReverse(fraction), seed));
}

// Sobol's second dimension at `index` with its bits still reversed: the generator matrix is Pascal's triangle
// mod 2, so by Lucas' theorem digit i of the point is the XOR of the index bits j whose binary digits include
// all of i's: a superset sum over GF(2), five shift-and-mask steps (one per bit of the 5-bit position).
RS_FN uint sobol_second_dimension_reversed(uint index)
{
    uint x = index;
    x ^= (x >> 1u) & 0x55555555u;
    x ^= (x >> 2u) & 0x33333333u;
    x ^= (x >> 4u) & 0x0f0f0f0fu;
    x ^= (x >> 8u) & 0x00ff00ffu;
    x ^= (x >> 16u) & 0x0000ffffu;
    return x;
}

// The sample's point in 2D dimension `dimension`, in [0,1)^2 (the top 24 bits, exactly representable).
RS_FN vec2 sobol_2d(SobolSampler s, uint dimension)
{
    uint h = pcg_hash(s.pixel_seed ^ pcg_hash(dimension));
    // Burley's shuffle: the index Owen-scrambled as if it were a fraction, so that each bit is flipped by the
    // bits above it; that maps every aligned block of 2^k indices onto another, and a block is a net.
    uint index = owen_scramble(s.index, h);
    uint hx = pcg_hash(h);
    uint hy = pcg_hash(hx);
    // Van der Corput's radical inverse is the reversed index, so its scramble is one permutation of it.
    uint x = bitfieldReverse(laine_karras_permutation(index, hx));
    uint y = bitfieldReverse(laine_karras_permutation(sobol_second_dimension_reversed(index), hy));
    return vec2(float(x >> 8u), float(y >> 8u)) * (1.0f / 16777216.0f);
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
