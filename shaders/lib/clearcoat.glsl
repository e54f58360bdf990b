// KHR_materials_clearcoat's textures at a hit: clearcoatTexture's R multiplies clearcoatFactor and
// clearcoatRoughnessTexture's G multiplies clearcoatRoughnessFactor (the extension's channels), and the
// coat's normal is clearcoatNormalTexture mapped around the interpolated normal, or without that texture
// the interpolated normal itself: the base's normalTexture does not bend the coat (the extension's text).
// The coat's BSDF is in shared/bsdf.h.
#ifndef RAYSTACK_LIB_CLEARCOAT_GLSL
#define RAYSTACK_LIB_CLEARCOAT_GLSL

#include "lib/textures.glsl"

// unmapped: the surface before material_at applied the base's normal map. Returns the coat's unit normal in
// world space, on the side the ray came from.
vec3 clearcoat_at(inout Material m, Surface unmapped)
{
    // Without coats in the scene the factor is a constant 0, so that lavapipe drops the coat's lobe from the
    // BSDF (shared/bsdf.h tests b.clearcoat == 0) instead of running it under a mask.
    if (!rs_clearcoat)
        m.clearcoat.x = 0.0;
    if (!(m.clearcoat.x > 0.0))
        return unmapped.shading_normal;
    uvec4 t = m.clearcoat_textures;
    uint n = uint(texture_records.length());
    if (t.x < n)
        m.clearcoat.x *= sample_texture(t.x, unmapped.texcoords).r;
    if (t.y < n)
        m.clearcoat.y *= sample_texture(t.y, unmapped.texcoords).g;
    if (t.z < n)
        return normal_mapped(unmapped, t.z);
    return unmapped.shading_normal;
}

#endif
