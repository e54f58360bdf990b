#version 460
#extension GL_GOOGLE_include_directive : require
// Ray casting (Appel, 1968): the nearest hit, shaded by Phong's local model with one shadow ray per light,
//   L = Le + ka Ia + sum over lights of s (kd (n.l) + ks (v.r)^q) E,
// where s is 0 or 1 from the shadow ray and E the light's irradiance at the point (lib/lights.glsl). The
// coefficients come from the material record (host/scene/material.h maps glTF materials to them). This is
// the classic model, not energy-normalised: the path tracer is the physically based integrator.

#include "lib/lights.glsl"
#include "lib/sampler.glsl"
#include "lib/surface.glsl"
#include "lib/textures.glsl"
#include "shared/ray_offset.h"

vec3 radiance(vec3 origin, vec3 direction, inout Sampler numbers, inout uint rays)
{
    ++rays;
    Hit hit;
    if (!trace_closest(origin, direction, 0.0, 1.0 / 0.0, hit))
        return vec3(0.0);
    Surface s = surface_at(hit, direction);
    Material m = material_at(s); // textures applied (lib/textures.glsl)
    vec3 v = -direction;
    vec3 L = (s.front_face || (m.flags.x & RS_MATERIAL_DOUBLE_SIDED) != 0u) ? m.emission.rgb : vec3(0.0);
    L += m.ambient.rgb * frame.ambient.rgb;
    vec3 shadow_origin = offset_ray_origin(s.position, s.geometric_normal);
    for (uint i = 0u; i < frame.image.z; ++i) {
        LightSample ls = sample_light(lights[i], s.position);
        float n_dot_l = dot(s.shading_normal, ls.direction);
        // A light below the geometric surface cannot reach it, whatever the shading normal says.
        if (n_dot_l <= 0.0 || dot(s.geometric_normal, ls.direction) <= 0.0 || all(equal(ls.irradiance, vec3(0.0))))
            continue;
        ++rays;
        if (trace_any(shadow_origin, ls.direction, 0.0, ls.distance * (1.0 - 1e-5)))
            continue;
        vec3 r = 2.0 * n_dot_l * s.shading_normal - ls.direction; // the mirror direction of l about n
        float v_dot_r = max(dot(v, r), 0.0);
        L += (m.diffuse.rgb * n_dot_l + m.specular.rgb * pow(v_dot_r, m.diffuse.w)) * ls.irradiance;
    }
    return L;
}

#include "lib/integrator_main.glsl"
