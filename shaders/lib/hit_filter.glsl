// The traversal's hook for primitives flagged RS_TRIANGLE_HIT_FILTERED: whether an intersection is a hit,
// by the material's alpha mode (shared/hit_filter.h; docs/textures.md); back faces are culled before it, by
// the primitive's own flag (lib/traverse.glsl). Called for every query, closest-hit and any-hit alike, so
// camera, secondary and shadow rays all see the same surfaces. Alpha is baseColorFactor.a times the
// baseColorTexture's alpha at level 0 (the traversal has no ray cone; level 0 also keeps minified cut-outs
// from dissolving), through the texture's TEXCOORD set and KHR_texture_transform.
#ifndef RAYSTACK_LIB_HIT_FILTER_GLSL
#define RAYSTACK_LIB_HIT_FILTER_GLSL

#include "lib/bindings.glsl"
#include "lib/scene_features.glsl"
#include "lib/texture_sampling.glsl"
#include "shared/hit_filter.h"

// tri: load_triangle(primitive); bary: the intersection's barycentric weights (or shape coordinates); origin,
// direction: the ray as traversed.
bool hit_exists(Triangle tri, uint primitive, vec3 bary, vec3 origin, vec3 direction)
{
    Material m = load_material(tri.material);
    uvec4 flags = m.flags;
    if ((flags.x & (RS_MATERIAL_ALPHA_MASK | RS_MATERIAL_ALPHA_BLEND)) == 0u)
        return true;
    float alpha = m.base_color.a;
    uint t = m.textures.x;
    if (rs_textures && t < uint(texture_records.length()) && (tri.flags & RS_PRIMITIVE_KIND_MASK) == RS_PRIMITIVE_TRIANGLE) {
        TriangleTexcoords tc = load_texcoords(primitive);
        alpha *= sample_texture(t, tc.t0 * bary.x + tc.t1 * bary.y + tc.t2 * bary.z).a;
    }
    return alpha_covers(flags.x, flags.y, alpha, stochastic_alpha_hash(origin, direction, primitive));
}

#endif
