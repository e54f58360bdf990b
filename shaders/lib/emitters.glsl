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

// Requires frame.options.z (the emitter count) > 0. u.x chooses the emitter, u.yz the point.
EmitterSample sample_emitter(vec3 u)
{
    uint k = find_emitter(u.x);
    Emitter e = emitters[k];
    Triangle tri = triangles[e.primitive];
    vec3 b = sample_triangle_barycentric(u.yz);
    EmitterSample s;
    s.position = tri.v0 * b.x + tri.v1 * b.y + tri.v2 * b.z;
    s.normal = normalize(cross(tri.v1 - tri.v0, tri.v2 - tri.v0));
    Material m = materials[tri.material];
    s.radiance = m.emission.rgb;
    s.double_sided = (m.flags.x & RS_MATERIAL_DOUBLE_SIDED) != 0u;
    s.pdf_area = e.pmf / e.area;
    s.primitive = e.primitive;
    return s;
}

#endif
