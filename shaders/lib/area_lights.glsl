// Soft shadows from area lights (layout.h, RS_LIGHT_AREA): the light's emitters, a range of the emitter
// table, are sampled with N stratified points (FrameParams::tracing.y), each tested by a shadow ray. With
// the point y drawn with density pdf(y) per unit area, the irradiance a sample stands for is
//   E = Le cos(theta_y) / (|y - x|^2 pdf(y)),
// theta_y the angle at the light, and the sample's Phong term (kd (n.l) + ks (v.r)^q) E is averaged over
// the N samples: the Monte Carlo estimate of the local term integrated over the light's area.
#ifndef RAYSTACK_LIB_AREA_LIGHTS_GLSL
#define RAYSTACK_LIB_AREA_LIGHTS_GLSL

#include "lib/emitters.glsl"
#include "lib/stratify.glsl"
#include "lib/traverse.glsl"
#include "shared/ray_offset.h"

// The light's emitter for u.x in proportion to power (a linear scan: a native area light has one or two
// primitives), u.x rescaled to [0, 1) within it for reuse. total: the sum of the range's pmf.
uint choose_light_emitter(uint first, uint count, float total, inout vec2 u)
{
    float target = u.x * total;
    float below = 0.0;
    uint k = first;
    for (; k + 1u < first + count; ++k) {
        if (target < below + load_emitter(k).pmf)
            break;
        below += load_emitter(k).pmf;
    }
    float pk = load_emitter(k).pmf;
    u.x = clamp((target - below) / pk, 0.0, 0.99999994);
    return k;
}

// p, ng, ns: the shaded point, its geometric and shading normals (on the viewer's side); v: unit, towards
// the viewer. kd, ks, q: the Phong terms. Returns the mean of the samples' Phong terms times irradiance.
vec3 area_light_term(Light light, vec3 p, vec3 ng, vec3 ns, vec3 v, vec3 kd, vec3 ks, float q, inout uint rng,
                     inout uint rays)
{
    uint first = light.kind.y;
    uint count = light.kind.z;
    uint n = frame.tracing.y;
    if (count == 0u || n == 0u)
        return vec3(0.0);
    float total = 0.0;
    for (uint k = first; k < first + count; ++k)
        total += load_emitter(k).pmf;
    if (!(total > 0.0))
        return vec3(0.0);
    vec3 origin = offset_ray_origin(p, ng);
    uint nx = strata_columns(n);
    vec3 sum = vec3(0.0);
    for (uint i = 0u; i < n; ++i) {
        vec2 u = stratified_sample(i, n, nx, rng);
        uint k = choose_light_emitter(first, count, total, u);
        EmitterSample e = sample_emitter_point(k, u);
        vec3 to_light = e.position - p;
        float d2 = dot(to_light, to_light);
        vec3 l = to_light * inversesqrt(d2);
        float cos_light = -dot(e.normal, l);
        float n_dot_l = dot(ns, l);
        if (e.double_sided)
            cos_light = abs(cos_light);
        if (!(cos_light > 0.0) || n_dot_l <= 0.0 || dot(ng, l) <= 0.0)
            continue;
        // Both ends moved off their surfaces, so the segment can hit neither the shaded surface nor the light.
        vec3 target = offset_ray_origin(e.position, dot(e.normal, l) < 0.0 ? e.normal : -e.normal);
        vec3 segment = target - origin;
        float distance = length(segment);
        ++rays;
        if (trace_any(origin, segment / distance, 0.0, distance))
            continue;
        // e.pdf_area counts the choice among all emitters (pmf); within this light it is pmf / total.
        vec3 irradiance = e.radiance * (cos_light / (d2 * e.pdf_area / total));
        vec3 r = 2.0 * n_dot_l * ns - l;
        float v_dot_r = max(dot(v, r), 0.0);
        sum += (kd * n_dot_l + ks * pow(v_dot_r, q)) * irradiance;
    }
    return sum / float(n);
}

#endif
