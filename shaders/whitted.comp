#version 460
#extension GL_GOOGLE_include_directive : require
// Whitted ray tracing ("An Improved Illumination Model for Shaded Display", CACM 23(6), 1980) in the seed
// lecture's form, with distributed soft shadows and glossy reflection (Cook et al. 1984):
//   L = L_local + w_refl L_reflected + w_trans L_refracted,
// L_local the Phong term with shadow rays (lib/classic_shading.glsl). The weights are the material's
// constant k_refl and k_trans, or in Fresnel mode F k_refl and (1 - F) k_trans with Schlick's F. Where
// Snell's law has no solution the light is totally internally reflected: F = 1 in Fresnel mode, and the
// k_trans share goes to the reflected ray with the constants.
//
// No recursion: an explicit stack of pending rays (lib/ray_stack.glsl) holds both branches of every hit, so
// the whole ray tree is traced. A branch is not traced past FrameParams::tracing.x bounces or when the
// luminance of its weight is below tracing_limits.x; a full stack drops its lightest branch and counts it.
//
// Random numbers are drawn in this order, which the CPU reference (host/reference/whitted_reference.cpp)
// follows: the pixel jitter, then for each ray taken from the stack: the area lights' stratified samples
// (two numbers each, lights in order), then the glossy rays' two numbers each.

#include "lib/classic_shading.glsl"
#include "lib/phong_lobe.glsl"
#include "lib/ray_stack.glsl"
#include "lib/sampler.glsl"
#include "lib/stratify.glsl"
#include "lib/textures.glsl"
#include "shared/optics.h"

void count_dropped(uint n)
{
    uint before = atomicAdd(counters.dropped.x, n);
    if (before + n < before)
        atomicAdd(counters.dropped.y, 1u);
}

vec3 radiance(vec3 origin, vec3 direction, inout Sampler numbers, inout uint rays)
{
    stack_size = 0u;
    stack_dropped = 0u;
    PendingRay camera_ray;
    camera_ray.origin = origin;
    camera_ray.depth = 0u;
    camera_ray.direction = direction;
    camera_ray.media_count = 0u;
    camera_ray.weight = vec3(1.0);
    camera_ray.media = uvec4(0u);
    push_ray(camera_ray);

    const uint max_depth = frame.tracing.x;
    const float min_contribution = frame.tracing_limits.x;
    vec3 L = vec3(0.0);
    while (stack_size > 0u) {
        PendingRay ray = pop_ray();
        ++rays;
        Hit hit;
        if (!trace_closest(ray.origin, ray.direction, 0.0, 1.0 / 0.0, hit)) {
            L += ray.weight * frame.environment.rgb;
            continue;
        }
        Surface s = surface_at(hit, ray.direction);
        Material m = material_at(s); // textures applied
        L += ray.weight * local_term(s, m, classic_colors(m, s), ray.direction, numbers.rng, rays);
        if (ray.depth >= max_depth)
            continue;
        vec3 k_refl = m.reflection.rgb;
        vec3 k_trans = m.transmission.rgb;
        bool transmits = any(greaterThan(k_trans, vec3(0.0)));
        if (!transmits && !any(greaterThan(k_refl, vec3(0.0))))
            continue;

        // Entering: from the ray's medium into the material. Leaving (a back face): from the material into
        // what encloses it. The normals of Surface already face the incoming ray, i.e. are flipped on a back face.
        // A thin wall (glTF transmission without KHR_materials_volume) lets the ray through unbent and
        // encloses no medium.
        bool thin = (m.flags.x & RS_MATERIAL_THIN_WALLED) != 0u;
        uvec4 media = ray.media;
        uint media_count = ray.media_count;
        float eta1, eta2;
        if (thin) {
            eta1 = medium_ior(media, media_count);
            eta2 = m.transmission.w;
        } else if (s.front_face) {
            eta1 = medium_ior(media, media_count);
            eta2 = m.transmission.w;
            if (transmits)
                enter_medium(media, media_count, s.material);
        } else {
            eta1 = m.transmission.w;
            if (transmits)
                leave_medium(media, media_count, s.material);
            eta2 = medium_ior(media, media_count);
        }

        // The shading normal, unless it would send the branch to the wrong side of the geometric surface.
        vec3 ng = s.geometric_normal;
        vec3 n = s.shading_normal;
        vec3 mirror = mirror_direction(ray.direction, n);
        if (dot(mirror, ng) <= 0.0)
            mirror = mirror_direction(ray.direction, ng);
        mirror = normalize(mirror);
        vec3 n_refr = n;
        vec3 refracted = vec3(0.0);
        bool refracts = transmits && refract_direction(ray.direction, -n_refr, eta1, eta2, refracted);
        if (thin) {
            refracts = transmits;
            refracted = ray.direction;
        } else if (refracts && dot(refracted, ng) >= 0.0) {
            n_refr = ng;
            refracts = refract_direction(ray.direction, -n_refr, eta1, eta2, refracted);
        }

        vec3 w_refl = k_refl;
        vec3 w_trans = vec3(0.0);
        if ((m.flags.x & RS_MATERIAL_FRESNEL) != 0u) {
            float f0 = m.specular_color.w >= 0.0 ? m.specular_color.w : fresnel_f0(eta1, eta2);
            // Schlick's cosine is the one on the optically thinner side, so F reaches 1 at the critical angle.
            float cos_theta = refracts && !thin && eta1 > eta2 ? -dot(refracted, n_refr) : -dot(ray.direction, n);
            float F = transmits && !refracts ? 1.0 : schlick_fresnel(f0, clamp(cos_theta, 0.0, 1.0));
            w_refl = F * k_refl;
            if (refracts)
                w_trans = (1.0 - F) * k_trans;
        } else if (refracts) {
            w_trans = k_trans;
        } else if (transmits) {
            w_refl += k_trans; // total internal reflection: the ray is reflected instead
        }

        PendingRay child;
        child.depth = ray.depth + 1u;
        // The refracted branch is pushed first, so that the reflected one is traced first.
        if (refracts && any(greaterThan(w_trans, vec3(0.0))) && weight_luminance(ray.weight * w_trans) >= min_contribution) {
            child.origin = offset_ray_origin(s.position, -ng);
            child.direction = normalize(refracted);
            child.weight = ray.weight * w_trans;
            child.media = media;
            child.media_count = media_count;
            push_ray(child);
        }
        if (any(greaterThan(w_refl, vec3(0.0))) && weight_luminance(ray.weight * w_refl) >= min_contribution) {
            child.origin = offset_ray_origin(s.position, ng);
            child.media = ray.media;
            child.media_count = ray.media_count;
            float lobe = m.reflection.w;
            if (lobe <= 0.0) {
                child.direction = mirror;
                child.weight = ray.weight * w_refl;
                push_ray(child);
            } else {
                // N rays at a camera ray's hit, one deeper down, so the tree does not grow as N^depth.
                uint count = ray.depth == 0u ? max(frame.tracing.z, 1u) : 1u;
                uint nx = strata_columns(count);
                child.weight = ray.weight * w_refl / float(count);
                for (uint i = 0u; i < count; ++i) {
                    vec3 d = sample_phong_lobe(mirror, lobe, stratified_sample(i, count, nx, numbers.rng));
                    if (dot(d, ng) <= 0.0)
                        continue; // below the surface: this share of the lobe is lost
                    child.direction = d;
                    push_ray(child);
                }
            }
        }
    }
    if (stack_dropped > 0u)
        count_dropped(stack_dropped);
    return L;
}

#include "lib/integrator_main.glsl"
