// Next-event estimation for the path tracer: at a scattering point, one shadow ray to a point sampled on the
// emitters (in proportion to power, shared/layout.h Emitter), one to a direction sampled from the
// environment map (a constant environment is left to BSDF sampling: lib/environment.glsl), and one to each
// punctual light. Area and environment samples are weighted against BSDF
// sampling of the same light by the power heuristic (Veach 1997, section 9.2); the matching weights for
// BSDF-sampled rays that hit an emitter or leave the scene are the mis_weight_* functions here, so that
// each pair sums to one. Punctual lights are deltas: only this estimator can reach them, with weight 1.
//
// Conventions: radiance in W sr^-1 m^-2; wo and the BSDF's directions are in the local shading frame; the
// returned values are the reflected radiance towards wo per unit path throughput.
#ifndef RAYSTACK_LIB_NEXT_EVENT_GLSL
#define RAYSTACK_LIB_NEXT_EVENT_GLSL

#include "lib/emitters.glsl"
#include "lib/environment.glsl"
#include "lib/lights.glsl"
#include "lib/media.glsl"
#include "lib/surface.glsl"
#include "lib/traverse.glsl"
#include "shared/bsdf.h"
#include "shared/ray_offset.h"
#include "shared/sampling.h"

// A scattering point as next-event estimation sees it.
struct ScatterPoint {
    vec3 position;
    vec3 geometric_normal; // unit, on the side the path arrived from
    ShadingFrame frame;    // around the shading normal
    vec3 wo;               // unit, local, towards where the path came from
    vec3 absorption_near;  // sigma_a, m^-1, of the medium on geometric_normal's side (lib/media.glsl)
    vec3 absorption_far;   // of the medium on the other side, which a ray through the surface enters
};

// Beer-Lambert transmittance of a shadow ray of `distance` from p along world direction d: a shadow ray that
// reaches its light crosses no surface, so it stays in the medium on the side it leaves to.
vec3 shadow_transmittance(ScatterPoint p, vec3 d, float distance)
{
    vec3 absorption = dot(d, p.geometric_normal) >= 0.0 ? p.absorption_near : p.absorption_far;
    return medium_transmittance(absorption, distance);
}

// The origin of a ray leaving p along world direction d: moved off the surface to the side d goes to.
vec3 scatter_origin(ScatterPoint p, vec3 d)
{
    return offset_ray_origin(p.position, dot(d, p.geometric_normal) >= 0.0 ? p.geometric_normal : -p.geometric_normal);
}

// The MIS weight of a BSDF-sampled ray (density bsdf_pdf per steradian) that hits an emitter of radiance
// `emission` at distance `distance`, where cos_light = |n_light . direction|.
float mis_weight_emitter_hit(float bsdf_pdf, vec3 emission, float distance, float cos_light)
{
    if (frame.options.z == 0u || !(cos_light > 0.0))
        return 1.0;
    float light_pdf = emitter_pdf_area(emission) * distance * distance / cos_light;
    return power_heuristic(bsdf_pdf, light_pdf);
}

// The MIS weight of a BSDF-sampled ray that leaves the scene along world direction d.
float mis_weight_environment_hit(float bsdf_pdf, vec3 d)
{
    return power_heuristic(bsdf_pdf, environment_pdf(d));
}

// u: the emitter and the point on it (sample_emitter).
vec3 next_event_emitters(ScatterPoint p, Bsdf b, vec2 u, inout uint rays)
{
    if (!rs_emitters || frame.options.z == 0u)
        return vec3(0.0);
    EmitterSample e = sample_emitter(u);
    vec3 to_light = e.position - p.position;
    float d2 = dot(to_light, to_light);
    if (!(d2 > 0.0))
        return vec3(0.0);
    float distance = sqrt(d2);
    vec3 l = to_light / distance;
    float cos_light = -dot(e.normal, l);
    if (e.double_sided)
        cos_light = abs(cos_light);
    if (!(cos_light > 0.0))
        return vec3(0.0);
    float bsdf_density;
    vec3 f = bsdf_eval_pdf(b, p.wo, to_local(p.frame, l), bsdf_density);
    if (all(equal(f, vec3(0.0))))
        return vec3(0.0);
    // Both ends moved off their surfaces, so that the segment can hit neither the point's surface nor the light.
    vec3 origin = scatter_origin(p, l);
    vec3 target = offset_ray_origin(e.position, dot(e.normal, l) < 0.0 ? e.normal : -e.normal);
    vec3 segment = target - origin;
    float length_segment = length(segment);
    ++rays;
    if (trace_any(origin, segment / length_segment, 0.0, length_segment))
        return vec3(0.0);
    float light_pdf = e.pdf_area * d2 / cos_light;
    float mis_light_pdf = emitter_pdf_area(e.radiance) * d2 / cos_light;
    float w = power_heuristic(mis_light_pdf, bsdf_density);
    return f * e.radiance * shadow_transmittance(p, l, distance) * (w / light_pdf);
}

// u: the point in the map's importance distribution (sample_environment).
vec3 next_event_environment(ScatterPoint p, Bsdf b, vec2 u, inout uint rays)
{
    if (!environment_emits() || !environment_has_map())
        return vec3(0.0);
    float light_pdf;
    vec3 radiance;
    vec3 l = sample_environment(u, light_pdf, radiance);
    if (!(light_pdf > 0.0) || all(equal(radiance, vec3(0.0))))
        return vec3(0.0);
    vec3 wi = to_local(p.frame, l);
    float bsdf_density;
    vec3 f = bsdf_eval_pdf(b, p.wo, wi, bsdf_density);
    if (all(equal(f, vec3(0.0))))
        return vec3(0.0);
    ++rays;
    if (trace_any(scatter_origin(p, l), l, 0.0, 1.0 / 0.0))
        return vec3(0.0);
    float w = power_heuristic(light_pdf, bsdf_density);
    return f * radiance * shadow_transmittance(p, l, 1.0 / 0.0) * (w / light_pdf);
}

vec3 next_event_punctual(ScatterPoint p, Bsdf b, inout uint rays)
{
    vec3 sum = vec3(0.0);
    if (!rs_punctual)
        return sum;
    for (uint i = 0u; i < frame.image.z; ++i) {
        Light light = lights[i];
        if (light.kind.x == RS_LIGHT_AREA) // its emitters are in the emitter table
            continue;
        LightSample ls = sample_light(light, p.position);
        if (all(equal(ls.irradiance, vec3(0.0))))
            continue;
        vec3 f = bsdf_eval(b, p.wo, to_local(p.frame, ls.direction));
        if (all(equal(f, vec3(0.0))))
            continue;
        ++rays;
        float t_max = ls.distance * (1.0 - 1e-5);
        if (trace_any(scatter_origin(p, ls.direction), ls.direction, 0.0, t_max))
            continue;
        // bsdf_eval includes the cosine at the point; the irradiance is on a surface facing the light.
        sum += f * ls.irradiance * shadow_transmittance(p, ls.direction, ls.distance);
    }
    return sum;
}

#endif
