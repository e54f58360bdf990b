// Glossy reflection as distributed ray tracing samples it (Cook, Porter, Carpenter 1984): directions around
// the mirror direction r with the density of a Phong lobe of exponent e,
//   p(w) = (e + 1) / (2 pi) cos^e(alpha),  alpha the angle between w and r,
// drawn by cos(alpha) = u.x^(1 / (e + 1)), azimuth 2 pi u.y. Each of N rays carries k_refl / N, so the lobe's
// integral is k_refl as for a perfect mirror.
#ifndef RAYSTACK_LIB_PHONG_LOBE_GLSL
#define RAYSTACK_LIB_PHONG_LOBE_GLSL

// Two unit vectors completing unit n to a right-handed orthonormal basis, without a branch on a threshold
// (Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 6(1), 2017).
void orthonormal_basis(vec3 n, out vec3 b1, out vec3 b2)
{
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float b = n.x * n.y * a;
    b1 = vec3(1.0 + s * n.x * n.x * a, s * b, -s * n.x);
    b2 = vec3(b, s + n.y * n.y * a, -n.y);
}

vec3 sample_phong_lobe(vec3 axis, float exponent, vec2 u)
{
    float cos_a = pow(u.x, 1.0 / (exponent + 1.0));
    float sin_a = sqrt(max(0.0, 1.0 - cos_a * cos_a));
    float phi = 6.28318531 * u.y;
    vec3 b1, b2;
    orthonormal_basis(axis, b1, b2);
    return normalize(sin_a * cos(phi) * b1 + sin_a * sin(phi) * b2 + cos_a * axis);
}

#endif
