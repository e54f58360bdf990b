// The explicit stack of pending rays that replaces Whitted's recursion: each entry is one branch of the ray
// tree, carrying the weight its radiance is added with (the product of the k_refl / k_trans / Fresnel
// factors on its way from the camera) and the media it travels in.
#ifndef RAYSTACK_LIB_RAY_STACK_GLSL
#define RAYSTACK_LIB_RAY_STACK_GLSL

#include "lib/bindings.glsl"
#include "shared/ray_tree.h"

struct PendingRay {
    vec3 origin;
    uint depth;      // 0 for the camera ray
    vec3 direction;  // unit
    uint media_count;
    vec3 weight;
    uvec4 media;     // material indices of the enclosing media, innermost at media_count - 1
};

struct RayStack {
    PendingRay rays[RS_RAY_STACK_SIZE];
    uint size;
    uint dropped;
};

float weight_luminance(vec3 w) { return dot(w, vec3(0.2126, 0.7152, 0.0722)); }

// A full stack keeps the heavier of the new ray and its lightest entry (the first of equal ones); the other
// is dropped and counted.
void push_ray(inout RayStack stack, PendingRay ray)
{
    if (stack.size < RS_RAY_STACK_SIZE) {
        stack.rays[stack.size++] = ray;
        return;
    }
    uint lightest = 0u;
    for (uint i = 1u; i < RS_RAY_STACK_SIZE; ++i)
        if (weight_luminance(stack.rays[i].weight) < weight_luminance(stack.rays[lightest].weight))
            lightest = i;
    if (weight_luminance(ray.weight) > weight_luminance(stack.rays[lightest].weight))
        stack.rays[lightest] = ray;
    ++stack.dropped;
}

// The index of refraction a ray travels in: its innermost medium's, 1 (vacuum, air) outside every medium.
float medium_ior(uvec4 media, uint count)
{
    return count == 0u ? 1.0 : materials[media[count - 1u]].transmission.w;
}

// Entering material m: m becomes the innermost medium; a full stack forgets its outermost one.
void enter_medium(inout uvec4 media, inout uint count, uint m)
{
    if (count == RS_MEDIA_STACK_SIZE) {
        for (uint i = 0u; i + 1u < RS_MEDIA_STACK_SIZE; ++i)
            media[i] = media[i + 1u];
        --count;
    }
    media[count++] = m;
}

// Leaving material m: its innermost entry is removed (nothing changes if the ray was not inside it).
void leave_medium(inout uvec4 media, inout uint count, uint m)
{
    for (uint i = count; i > 0u; --i) {
        if (media[i - 1u] == m) {
            for (uint j = i - 1u; j + 1u < count; ++j)
                media[j] = media[j + 1u];
            --count;
            return;
        }
    }
}

#endif
