#version 460
#extension GL_GOOGLE_include_directive : require
// Not an integrator: shared/classic_terms.h evaluated on the device for tests/gpu/test_classic_terms_gpu.cpp,
// which compares the numbers with the host's compilation of the same header.
//   binding 0: 3 vec4s per case: (base_color, metallic), (roughness, specular, transmission, ior),
//              (specular_color, unused)
//   binding 1: 5 vec4s per case: (ka, q), (kd, lobe), (ks, fresnel), (k_refl, 0), (k_trans, 0)

#include "shared/classic_terms.h"

layout(local_size_x = 64) in;

layout(std430, set = 0, binding = 0) readonly buffer InputBlock { vec4 inputs[]; };
layout(std430, set = 0, binding = 1) writeonly buffer OutputBlock { vec4 outputs[]; };
layout(push_constant) uniform CountBlock { uvec4 count; };

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= count.x)
        return;
    vec4 a = inputs[3u * i], b = inputs[3u * i + 1u], c = inputs[3u * i + 2u];
    ClassicTerms t = classic_terms(a.rgb, a.w, b.x, b.y, c.rgb, b.z, b.w);
    outputs[5u * i] = vec4(t.ka, t.q);
    outputs[5u * i + 1u] = vec4(t.kd, t.lobe);
    outputs[5u * i + 2u] = vec4(t.ks, t.fresnel);
    outputs[5u * i + 3u] = vec4(t.k_refl, 0.0);
    outputs[5u * i + 4u] = vec4(t.k_trans, 0.0);
}
