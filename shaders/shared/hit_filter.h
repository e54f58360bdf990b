// Whether a ray-primitive intersection is a hit: glTF's alpha modes (3.9.4) and back-face culling of
// single-sided materials (3.9.6). Shared by the shaders' traversal (lib/hit_filter.glsl) and the CPU
// traversal's filter (host/packed/hit_filter.cpp), so that both decide alike (docs/textures.md).
//
//   OPAQUE: alpha is ignored.
//   MASK:   the surface exists where alpha >= alphaCutoff, and nowhere else, for every ray.
//   BLEND:  stochastic transparency (Enderton et al., "Stochastic Transparency", I3D 2010): the surface
//           exists with probability alpha. The coin is a hash of the ray and the primitive, so one query
//           decides the same way at every visit of a primitive, different rays (samples, bounces, shadow rays)
//           decide independently, and the mean over samples is the alpha-blended image. A camera ray that
//           is the same in every sample (raycast at 1 spp, the pixel centre) sees the same coin every time.
#ifndef RAYSTACK_SHADERS_SHARED_HIT_FILTER_H
#define RAYSTACK_SHADERS_SHARED_HIT_FILTER_H

#include "shared/lang.h"
#include "shared/layout.h"
#include "shared/random.h"

#ifdef __cplusplus
namespace rs::gpu {
#endif

// The stored form of alphaCutoff (Material::flags.y).
RS_FN uint alpha_cutoff_bits(float cutoff) { return floatBitsToUint(cutoff); }

// BLEND's coin: a uniform 32-bit hash of the ray (origin, direction as given to the traversal) and the
// primitive's index (leaf order).
RS_FN uint stochastic_alpha_hash(vec3 origin, vec3 direction, uint primitive)
{
    uint h = pcg_hash(primitive + 0x9E3779B9u);
    h = pcg_hash(h ^ floatBitsToUint(origin.x));
    h = pcg_hash(h ^ floatBitsToUint(origin.y));
    h = pcg_hash(h ^ floatBitsToUint(origin.z));
    h = pcg_hash(h ^ floatBitsToUint(direction.x));
    h = pcg_hash(h ^ floatBitsToUint(direction.y));
    return pcg_hash(h ^ floatBitsToUint(direction.z));
}

// Whether a surface of the given material flags (Material::flags.x, .y) and alpha (baseColorFactor.a times the
// baseColorTexture's alpha) is there for a ray whose coin is `hash`.
RS_FN bool alpha_covers(uint material_flags, uint cutoff_bits, float alpha, uint hash)
{
    if ((material_flags & RS_MATERIAL_ALPHA_MASK) != 0u)
        return alpha >= uintBitsToFloat(cutoff_bits);
    if ((material_flags & RS_MATERIAL_ALPHA_BLEND) != 0u)
        return float(hash >> 8u) * (1.0f / 16777216.0f) < alpha;
    return true;
}

// A triangle flagged RS_TRIANGLE_CULL_BACK_FACES (counter-clockwise front, layout.h) seen from behind.
// Edge-on rays are not culled. Analytic shapes are never flagged (no glTF material culls them). The flag,
// not the material, says it, so that the traversal reads no material for culling.
RS_FN bool back_face_culled(Triangle tri, vec3 direction)
{
    if ((tri.flags & RS_TRIANGLE_CULL_BACK_FACES) == 0u)
        return false;
    return dot(cross(tri.v1 - tri.v0, tri.v2 - tri.v0), direction) > 0.0f;
}

#ifdef __cplusplus
} // namespace rs::gpu
#endif
#endif
