// The explicit stack of pending rays that replaces Whitted's recursion: each entry is one branch of the ray
// tree, carrying the weight its radiance is added with (the product of the k_refl / k_trans / Fresnel
// factors on its way from the camera) and the media it travels in.
//
// The stack lives in private global arrays of vec4s rather than in a struct passed to functions: passing a
// 1 KiB struct inout copies it at every call, and array-of-struct copies make lavapipe's shader compiler
// (LLVM) take minutes.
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

// Entry i: origin and depth, direction and media count, weight, media.
vec4 stack_origin[RS_RAY_STACK_SIZE];
vec4 stack_direction[RS_RAY_STACK_SIZE];
vec3 stack_weight[RS_RAY_STACK_SIZE];
uvec4 stack_media[RS_RAY_STACK_SIZE];
uint stack_size = 0u;
uint stack_dropped = 0u;

float weight_luminance(vec3 w) { return dot(w, vec3(0.2126, 0.7152, 0.0722)); }

void store_ray(uint i, PendingRay ray)
{
    stack_origin[i] = vec4(ray.origin, uintBitsToFloat(ray.depth));
    stack_direction[i] = vec4(ray.direction, uintBitsToFloat(ray.media_count));
    stack_weight[i] = ray.weight;
    stack_media[i] = ray.media;
}

// A full stack keeps the heavier of the new ray and its lightest entry (the first of equal ones); the other
// is dropped and counted.
void push_ray(PendingRay ray)
{
    if (stack_size < RS_RAY_STACK_SIZE) {
        store_ray(stack_size++, ray);
        return;
    }
    uint lightest = 0u;
    float lightest_luminance = weight_luminance(stack_weight[0]);
    for (uint i = 1u; i < RS_RAY_STACK_SIZE; ++i) {
        float l = weight_luminance(stack_weight[i]);
        if (l < lightest_luminance) {
            lightest = i;
            lightest_luminance = l;
        }
    }
    if (weight_luminance(ray.weight) > lightest_luminance)
        store_ray(lightest, ray);
    ++stack_dropped;
}

PendingRay pop_ray()
{
    uint i = --stack_size;
    PendingRay ray;
    ray.origin = stack_origin[i].xyz;
    ray.depth = floatBitsToUint(stack_origin[i].w);
    ray.direction = stack_direction[i].xyz;
    ray.media_count = floatBitsToUint(stack_direction[i].w);
    ray.weight = stack_weight[i];
    ray.media = stack_media[i];
    return ray;
}

// The index of refraction a ray travels in: its innermost medium's, 1 (vacuum, air) outside every medium.
float medium_ior(uvec4 media, uint count)
{
    return count == 0u ? 1.0 : load_material(media[count - 1u]).transmission.w;
}

// Entering material m: m becomes the innermost medium; a full stack forgets its outermost one.
void enter_medium(inout uvec4 media, inout uint count, uint m)
{
    if (count == RS_MEDIA_STACK_SIZE) {
        media = uvec4(media.yzw, 0u);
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
