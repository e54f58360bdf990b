// Sampling the emitter table (shared/layout.h, Emitter): an emitter in proportion to its power, then a
// point uniformly by area on it. Used for next-event estimation and soft shadows.
#ifndef RAYSTACK_LIB_EMITTERS_GLSL
#define RAYSTACK_LIB_EMITTERS_GLSL

#include "lib/bindings.glsl"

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
        if (u < emitters[mid].cdf)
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

// Uniform point of the unit disk from two uniform numbers: Shirley and Chiu's concentric map ("A Low
// Distortion Map Between Disk and Square", JGT 2(3), 1997), which keeps strata of the square compact.
vec2 sample_disk_concentric(vec2 u)
{
    vec2 a = 2.0 * u - 1.0;
    if (a.x == 0.0 && a.y == 0.0)
        return vec2(0.0);
    const float quarter_pi = 0.78539816;
    float r = abs(a.x) > abs(a.y) ? a.x : a.y;
    float phi = abs(a.x) > abs(a.y) ? quarter_pi * (a.y / a.x) : 2.0 * quarter_pi - quarter_pi * (a.x / a.y);
    return r * vec2(cos(phi), sin(phi));
}

// A point uniform by area on a primitive of any kind (shared/layout.h), and its front-face unit normal.
void sample_primitive_point(Triangle prim, vec2 u, out vec3 position, out vec3 normal)
{
    uint kind = prim.flags & RS_PRIMITIVE_KIND_MASK;
    if (kind == RS_PRIMITIVE_SPHERE) {
        float z = 1.0 - 2.0 * u.x; // Archimedes: uniform in z is uniform by area
        float r = sqrt(max(0.0, 1.0 - z * z));
        float phi = 6.28318531 * u.y;
        normal = vec3(r * cos(phi), r * sin(phi), z);
        position = prim.v0 + prim.v1.x * normal;
    } else if (kind == RS_PRIMITIVE_PLANE || kind == RS_PRIMITIVE_DISK) {
        vec2 ab = kind == RS_PRIMITIVE_PLANE ? 2.0 * u - 1.0 : sample_disk_concentric(u);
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
    Emitter e = emitters[k];
    Triangle tri = triangles[e.primitive];
    EmitterSample s;
    sample_primitive_point(tri, u, s.position, s.normal);
    Material m = materials[tri.material];
    s.radiance = m.emission.rgb;
    s.double_sided = (m.flags.x & RS_MATERIAL_DOUBLE_SIDED) != 0u;
    s.pdf_area = e.pmf / e.area;
    s.primitive = e.primitive;
    return s;
}

// Requires frame.options.z (the emitter count) > 0. u.x chooses the emitter, u.yz the point.
EmitterSample sample_emitter(vec3 u)
{
    return sample_emitter_point(find_emitter(u.x), u.yz);
}

#endif
