// Radiance arriving from infinitely far away (rays that leave the scene): a constant colour, optionally
// times an equirectangular map (shared/environment_map.h), and the map's importance sampling for
// next-event estimation: texels in proportion to luminance x sin(theta). A constant colour is not sampled
// as a light: BSDF sampling alone is the better estimator of a uniform environment (exact for a
// Lambertian surface), where uniform light samples would only add variance through MIS.
#ifndef RAYSTACK_LIB_ENVIRONMENT_GLSL
#define RAYSTACK_LIB_ENVIRONMENT_GLSL

#include "lib/bindings.glsl"
#include "lib/scene_features.glsl"
#include "shared/environment_map.h"
#include "shared/sampling.h"

bool environment_emits() { return any(greaterThan(frame.environment.rgb, vec3(0.0))); }
bool environment_has_map() { return rs_environment_map && frame.path.z > 0u && frame.path.w > 0u; }

uint environment_texel_index(vec3 map_direction, out float sin_theta)
{
    uint w = frame.path.z;
    uint h = frame.path.w;
    vec2 uv = environment_uv(map_direction);
    sin_theta = sqrt(max(0.0, 1.0 - map_direction.y * map_direction.y));
    uint x = min(uint(uv.x * float(w)), w - 1u);
    uint y = min(uint(uv.y * float(h)), h - 1u);
    return y * w + x;
}

// The probability of choosing the texel at index i (row y) of the map.
float environment_texel_probability(uint i, uint y)
{
    uint w = frame.path.z;
    uint row_start = y * w;
    float below = i > row_start ? environment_map[i - 1u].w : 0.0;
    return environment_map[w * frame.path.w + y].y * (environment_map[i].w - below);
}

// Radiance along the unit world direction d, W sr^-1 m^-2.
vec3 environment_radiance(vec3 d)
{
    vec3 L = frame.environment.rgb;
    if (environment_has_map()) {
        float sin_theta;
        L *= environment_map[environment_texel_index(environment_to_map(d, frame.environment.w), sin_theta)].rgb;
    }
    return L;
}

// The density per steradian with which sample_environment draws d; 0 without a map (not sampled).
float environment_pdf(vec3 d)
{
    if (!environment_has_map())
        return 0.0;
    float sin_theta;
    uint i = environment_texel_index(environment_to_map(d, frame.environment.w), sin_theta);
    if (!(sin_theta > 0.0))
        return 0.0;
    float p = environment_texel_probability(i, i / frame.path.z);
    return p * float(frame.path.z * frame.path.w) / (2.0 * RS_PI * RS_PI * sin_theta);
}

// The first of `count` increasing CDF values at environment_map[first + k] (component c) that exceeds u.
uint environment_search(uint first, uint count, bool marginal, float u)
{
    uint lo = 0u;
    uint hi = count - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) / 2u;
        vec4 e = environment_map[first + mid];
        if (u < (marginal ? e.x : e.w))
            hi = mid;
        else
            lo = mid + 1u;
    }
    return lo;
}

// A world direction drawn from the map's distribution, with its density per steradian and the radiance
// it brings. Requires a map.
vec3 sample_environment(vec2 u, out float pdf, out vec3 radiance)
{
    radiance = frame.environment.rgb;
    uint w = frame.path.z;
    uint h = frame.path.w;
    uint y = environment_search(w * h, h, true, u.x);
    uint x = environment_search(y * w, w, false, u.y);
    // The numbers rescaled within the chosen row's and column's CDF steps place the point in the texel.
    float row_lo = y > 0u ? environment_map[w * h + y - 1u].x : 0.0;
    float row_hi = environment_map[w * h + y].x;
    float col_lo = x > 0u ? environment_map[y * w + x - 1u].w : 0.0;
    vec4 texel = environment_map[y * w + x];
    float fv = clamp((u.x - row_lo) / max(row_hi - row_lo, 1e-30), 0.0, 0.99999994);
    float fu = clamp((u.y - col_lo) / max(texel.w - col_lo, 1e-30), 0.0, 0.99999994);
    vec3 d = environment_direction(vec2((float(x) + fu) / float(w), (float(y) + fv) / float(h)));
    float sin_theta = sqrt(max(0.0, 1.0 - d.y * d.y));
    float p = environment_texel_probability(y * w + x, y);
    pdf = sin_theta > 0.0 ? p * float(w * h) / (2.0 * RS_PI * RS_PI * sin_theta) : 0.0;
    radiance *= texel.rgb;
    return environment_from_map(d, frame.environment.w);
}

#endif
