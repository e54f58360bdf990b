// The local term of the seed lecture's model at a hit, with a shadow ray per punctual light and N for each
// area light:
//   L_local = Le + ka Ia + sum over lights of s (kd (n.l) + ks (v.r)^q) E,
// s the shadow test, E the light's irradiance (lib/lights.glsl, lib/area_lights.glsl). Not energy-normalised:
// the classic model, as raycast evaluates it.
#ifndef RAYSTACK_LIB_CLASSIC_SHADING_GLSL
#define RAYSTACK_LIB_CLASSIC_SHADING_GLSL

#include "lib/area_lights.glsl"
#include "lib/lights.glsl"
#include "lib/surface.glsl"
#include "shared/ray_offset.h"

struct ClassicColors {
    vec3 ka;
    vec3 kd;
};

// ka and kd at the hit after the checkerboard (material.h): cubic cells of side checker.w in world space;
// the point is taken a hair inside the surface (against its front normal) so that a face lying on a cell
// boundary gets one colour, not noise. In odd cells kd becomes the checker colour c, and ka becomes c times
// ka's luminance over kd's, so that the cells keep their ratio of ambient to diffuse light.
ClassicColors classic_colors(Material m, Surface s)
{
    ClassicColors c;
    c.ka = m.ambient.rgb;
    c.kd = m.diffuse.rgb;
    float cell = m.checker.w;
    if (cell > 0.0) {
        vec3 front = s.front_face ? s.geometric_normal : -s.geometric_normal;
        vec3 index = floor((s.position - front * (1e-4 * cell)) / cell);
        if (((int(index.x) + int(index.y) + int(index.z)) & 1) != 0) {
            const vec3 y = vec3(0.2126, 0.7152, 0.0722);
            float kd_luminance = dot(c.kd, y);
            if (kd_luminance > 0.0)
                c.ka = m.checker.rgb * (dot(c.ka, y) / kd_luminance);
            c.kd = m.checker.rgb;
        }
    }
    return c;
}

// direction: the ray's direction (towards the surface).
vec3 local_term(Surface s, Material m, ClassicColors c, vec3 direction, inout uint rng, inout uint rays)
{
    vec3 v = -direction;
    vec3 L = (s.front_face || (m.flags.x & RS_MATERIAL_DOUBLE_SIDED) != 0u) ? m.emission.rgb : vec3(0.0);
    L += c.ka * frame.ambient.rgb;
    vec3 ks = m.specular.rgb;
    float q = m.diffuse.w;
    vec3 shadow_origin = offset_ray_origin(s.position, s.geometric_normal);
    for (uint i = 0u; i < frame.image.z; ++i) {
        Light light = lights[i];
        if (light.kind.x == RS_LIGHT_AREA) {
            L += area_light_term(light, s.position, s.geometric_normal, s.shading_normal, v, c.kd, ks, q, rng, rays);
            continue;
        }
        LightSample ls = sample_light(light, s.position);
        float n_dot_l = dot(s.shading_normal, ls.direction);
        // A light below the geometric surface cannot reach it, whatever the shading normal says.
        if (n_dot_l <= 0.0 || dot(s.geometric_normal, ls.direction) <= 0.0 || all(equal(ls.irradiance, vec3(0.0))))
            continue;
        ++rays;
        if (trace_any(shadow_origin, ls.direction, 0.0, ls.distance * (1.0 - 1e-5)))
            continue;
        vec3 r = 2.0 * n_dot_l * s.shading_normal - ls.direction; // the mirror direction of l about n
        float v_dot_r = max(dot(v, r), 0.0);
        L += (c.kd * n_dot_l + ks * pow(v_dot_r, q)) * ls.irradiance;
    }
    return L;
}

#endif
