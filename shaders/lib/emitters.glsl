// Sampling the emitter table (shared/layout.h, Emitter): an emitter in proportion to its power, then a
// point uniformly by area on it. Used for next-event estimation and soft shadows.
#ifndef RAYSTACK_LIB_EMITTERS_GLSL
#define RAYSTACK_LIB_EMITTERS_GLSL

#include "lib/bindings.glsl"
#include "lib/scene_features.glsl"
#include "shared/sampling.h"

struct EmitterSample {
    vec3 position;
    vec3 normal;      // unit geometric normal of the emitting front face
    vec3 radiance;    // emitted radiance, W sr^-1 m^-2
    float pdf_area;   // probability density of this point per unit area (emitter choice included)
    uint primitive;
    bool double_sided;
};

// The first emitter whose cdf exceeds u (binary search; the table's last cdf is 1).
uint find_emitter(float u)
{
    uint lo = 0u;
    uint hi = frame.options.z - 1u;
    while (lo < hi) {
        uint mid = (lo + hi) / 2u;
        if (u < load_emitter(mid).cdf)
            hi = mid;
        else
            lo = mid + 1u;
    }
    return lo;
}

// Uniform point on a triangle from two uniform numbers: the square-root parameterisation
// (Shirley and Chiu, "A Low Distortion Map Between Disk and Square", and pbrt-v4's SampleUniformTriangle).
vec3 sample_triangle_barycentric(vec2 u)
{
    float s = sqrt(u.x);
    return vec3(1.0 - s, s * (1.0 - u.y), s * u.y);
}

// A point uniform by area on a primitive of any kind (shared/layout.h), and its front-face unit normal.
void sample_primitive_point(Triangle prim, vec2 u, out vec3 position, out vec3 normal)
{
    uint kind = rs_analytic ? prim.flags & RS_PRIMITIVE_KIND_MASK : RS_PRIMITIVE_TRIANGLE;
    if (kind == RS_PRIMITIVE_SPHERE) {
        normal = sample_uniform_sphere(u);
        position = prim.v0 + prim.v1.x * normal;
    } else if (kind == RS_PRIMITIVE_PLANE || kind == RS_PRIMITIVE_DISK) {
        vec2 ab = kind == RS_PRIMITIVE_PLANE ? 2.0 * u - 1.0 : sample_concentric_disk(u);
        position = prim.v0 + ab.x * prim.v1 + ab.y * prim.v2;
        normal = normalize(cross(prim.v1, prim.v2));
    } else {
        vec3 b = sample_triangle_barycentric(u);
        position = prim.v0 * b.x + prim.v1 * b.y + prim.v2 * b.z;
        normal = normalize(cross(prim.v1 - prim.v0, prim.v2 - prim.v0));
    }
}

// A point uniform by area on emitter k; pdf_area includes the probability pmf of choosing k.
EmitterSample sample_emitter_point(uint k, vec2 u)
{
    Emitter e = load_emitter(k);
    Triangle tri = load_triangle(e.primitive);
    EmitterSample s;
    sample_primitive_point(tri, u, s.position, s.normal);
    Material m = load_material(tri.material);
    s.radiance = m.emission.rgb;
    s.double_sided = (m.flags.x & RS_MATERIAL_DOUBLE_SIDED) != 0u;
    s.pdf_area = e.pmf / e.area;
    s.primitive = e.primitive;
    return s;
}

// Requires frame.options.z (the emitter count) > 0. u.x chooses the emitter and, rescaled to [0,1) within
// the chosen emitter's interval of the cdf, is reused with u.y for the point (pbrt-v4's sample remapping):
// so the two numbers stay one stratified 2D point across all the emitters, which a low-discrepancy sampler
// relies on (lib/sampler.glsl).
EmitterSample sample_emitter(vec2 u)
{
    uint k = find_emitter(u.x);
    float below = k > 0u ? load_emitter(k - 1u).cdf : 0.0;
    float width = load_emitter(k).cdf - below;
    float x = width > 0.0 ? min((u.x - below) / width, 0.99999994) : 0.5;
    return sample_emitter_point(k, vec2(max(x, 0.0), u.y));
}

// The density per unit area with which sample_emitter draws a point of an emitter of radiance `emission`:
// pmf / area = (luminance x area / total) / area, the same for every point of every emitter of that
// radiance, so a ray that hits an emitter needs no table lookup for its MIS weight (path tracer). An
// emitter kind sampled otherwise than uniformly by area needs its own density here.
float emitter_pdf_area(vec3 emission)
{
    return dot(emission, vec3(0.2126, 0.7152, 0.0722)) * frame.path_lights.x;
}

#endif
