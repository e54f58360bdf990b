// The main shared by every integrator: one invocation per pixel of the dispatch's tile, looping over the
// dispatch's samples. An integrator defines `vec3 radiance(vec3 origin, vec3 direction, inout Sampler numbers,
// inout uint rays)` (lib/sampler.glsl) before including this file.
#ifndef RAYSTACK_LIB_INTEGRATOR_MAIN_GLSL
#define RAYSTACK_LIB_INTEGRATOR_MAIN_GLSL

#include "lib/camera.glsl"
#include "lib/counters.glsl"
#include "lib/sampler.glsl"

layout(local_size_x = RS_WORKGROUP_SIZE_X, local_size_y = RS_WORKGROUP_SIZE_Y) in;

void main()
{
    load_frame();
    uvec2 local = gl_GlobalInvocationID.xy;
    if (local.x >= dispatch.tile.z || local.y >= dispatch.tile.w)
        return;
    uvec2 pixel = dispatch.tile.xy + local;
    uint pixel_index = pixel.y * frame.image.x + pixel.x;
    // Samples are added one by one in sample order onto the stored sum, so the float additions, and so the
    // image, are the same however the samples are batched into dispatches.
    vec4 sum = accumulation[pixel_index];
    float count_before = sum.w;
    uint rays = 0u;
    uint dropped = 0u;
    for (uint k = 0u; k < dispatch.samples.y; ++k) {
        Sampler numbers = sampler_start(pixel_index, dispatch.samples.x + k);
        // Box filter: sample positions uniform over the pixel square; the centre when jitter is off.
        vec2 jitter = vec2(0.5);
        if ((frame.options.y & RS_FRAME_JITTER) != 0u)
            jitter = sampler_2d(numbers, RS_DIMENSION_PIXEL);
        vec3 origin;
        vec3 direction;
        camera_ray(vec2(pixel) + jitter, numbers, origin, direction);
        vec3 L = radiance(origin, direction, numbers, rays);
        if (is_finite(L))
            sum += vec4(L, 1.0);
        else
            ++dropped;
    }
    accumulation[pixel_index] = sum;
    count_rays(rays);
    if (dropped > 0u)
        atomicAdd(counters.nonfinite.x, dropped);
    // Mesa 22.3's lavapipe ends every loop of an invocation once they have run 65535 iterations together
    // (gallivm's loop limiter), which would cut the sample loop short without a trace: such invocations are
    // counted. The check is on the float count, which the compiler cannot fold away as it could the loop
    // counter.
    if (sum.w - count_before + float(dropped) < float(dispatch.samples.y))
        atomicAdd(counters.nonfinite.y, 1u);
}

#endif
