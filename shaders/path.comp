#version 460
#extension GL_GOOGLE_include_directive : require
// Unidirectional Monte Carlo path tracing (Kajiya 1986) with next-event estimation and multiple importance
// sampling (Veach 1997): each sample follows one path from the camera, iteratively, carrying its throughput
// (the product of BSDF weights f |cos| / pdf). At every vertex the emitters, the environment and the
// punctual lights are sampled (lib/next_event.glsl), then the BSDF (shared/bsdf.h) chooses the next
// direction; emitters and the environment that a BSDF-sampled ray reaches count with the complementary
// power-heuristic weight, fully after a delta lobe or a camera ray.
//
// Path length (docs/path-tracing.md): counted in segments, the camera ray being the first, as in Mitsuba 3's
// max_depth and the shared references: at most FrameParams::path.x segments (16: camera, at most 15
// scattering events, emitter). A directly seen emitter is a path of length 1, direct lighting of the first
// hit one of length 2. Russian roulette decides whether a path continues once it has path.y segments
// (5), with survival probability min(max channel of throughput x eta^2, 0.95), eta^2 undoing the radiance
// scaling of refraction (pbrt-v4's etaScale), so that it is unbiased.
//
// Media (KHR_materials_volume, lib/media.glsl): the path carries the stack of volumes it is inside; every
// segment, shadow rays included, is attenuated by the innermost one's Beer-Lambert transmittance.
//
// Sampling (lib/sampler.glsl): every number a path draws has a fixed dimension, so that the low-discrepancy
// sampler stratifies each decision across a pixel's samples: after the camera's, each scattering vertex
// owns RS_DIMENSIONS_PER_VERTEX 2D dimensions.
#define RS_INTEGRATOR_NUMBERS_DIMENSIONS

#include "lib/clearcoat.glsl"
#include "lib/media.glsl"
#include "lib/next_event.glsl"
#include "lib/sampler.glsl"
#include "lib/surface.glsl"
#include "lib/textures.glsl"
#include "shared/bsdf.h"
#include "shared/sampling.h"

// A scattering vertex's dimensions, from its first (RS_DIMENSIONS_CAMERA + RS_DIMENSIONS_PER_VERTEX x the
// vertex's index from 0).
const uint RS_VERTEX_BSDF_DIRECTION = 0u; // the BSDF sample's direction (bsdf_sample u.yz)
const uint RS_VERTEX_EMITTER = 1u;        // the emitter and the point on it (sample_emitter)
const uint RS_VERTEX_CHOICES = 2u;        // x: which BSDF lobe (bsdf_sample u.x), y: Russian roulette
const uint RS_VERTEX_ENVIRONMENT = 3u;    // the direction to the environment map
const uint RS_DIMENSIONS_PER_VERTEX = 4u;

// The native format's procedural checkerboard (layout.h Material::checker): in odd cubic cells of side
// checker.w the base colour is checker.rgb; the point is taken a hair inside the surface, as whitted does
// (lib/classic_shading.glsl), so that a face on a cell boundary gets one colour.
void apply_checker(inout Material m, Surface s)
{
    float cell = m.checker.w;
    if (!(cell > 0.0))
        return;
    vec3 front = s.front_face ? s.geometric_normal : -s.geometric_normal;
    vec3 index = floor((s.position - front * (1e-4 * cell)) / cell);
    if (((int(index.x) + int(index.y) + int(index.z)) & 1) != 0)
        m.base_color.rgb = m.checker.rgb;
}

vec3 radiance(vec3 origin, vec3 direction, inout Sampler numbers, inout uint rays)
{
    vec3 L = vec3(0.0);
    vec3 throughput = vec3(1.0);
    float eta_scale = 1.0;
    // The density of the BSDF sample that chose `direction`, for the MIS weight of what it reaches; none
    // (full weight) for the camera ray and after a delta lobe.
    bool full_weight = true;
    float travelled = 0.0; // metres along the path before this segment: the ray cone keeps the pixel's spread
    float bsdf_pdf_previous = 0.0;
    MediumStack media = medium_vacuum();
    for (uint segments = 1u;; ++segments) {
        ++rays;
        Hit hit;
        if (!trace_closest(origin, direction, 0.0, 1.0 / 0.0, hit)) {
            throughput *= medium_transmittance(media.absorption, 1.0 / 0.0);
            if (environment_emits()) {
                float w = full_weight ? 1.0 : mis_weight_environment_hit(bsdf_pdf_previous, direction);
                L += throughput * environment_radiance(direction) * w;
            }
            break;
        }
        throughput *= medium_transmittance(media.absorption, hit.t);
        Surface s = surface_at(hit, direction);
        if (rs_textures)
            s.cone_width += pixel_spread_angle() * travelled; // mip levels (docs/textures.md)
        travelled += hit.t;
        Surface unmapped = s;
        Material m = material_at(s); // textures applied
        vec3 coat_normal = clearcoat_at(m, unmapped);
        // Emission leaves the front face only, unless the material is double-sided (glTF 2.0, 3.9.5).
        if ((s.front_face || (m.flags.x & RS_MATERIAL_DOUBLE_SIDED) != 0u) && any(greaterThan(m.emission.rgb, vec3(0.0)))) {
            float w = full_weight ? 1.0
                                  : mis_weight_emitter_hit(bsdf_pdf_previous, m.emission.rgb, hit.t,
                                                           abs(dot(s.geometric_normal, direction)));
            L += throughput * m.emission.rgb * w;
        }
        if (segments >= frame.path.x)
            break;

        apply_checker(m, s);
        Bsdf b = make_bsdf(m, s.front_face);
        // Folded to a constant where no material has other lobes (lib/scene_features.glsl), so that lavapipe
        // does not run them under a mask.
        if (!rs_non_lambert)
            b.is_lambert = true;
        if (bsdf_is_black(b))
            break;
        ScatterPoint p;
        p.position = s.position;
        p.geometric_normal = s.geometric_normal;
        p.frame = make_frame(s.shading_normal);
        p.wo = to_local(p.frame, -direction);
        b.coat_normal = normalize(to_local(p.frame, coat_normal));
        p.absorption_near = media.absorption;
        p.absorption_far = medium_beyond(media, m, s.material, s.front_face, s.geometric_normal, -s.geometric_normal).absorption;
        uint vertex = RS_DIMENSIONS_CAMERA + RS_DIMENSIONS_PER_VERTEX * (segments - 1u);
        vec2 choices = sampler_2d(numbers, vertex + RS_VERTEX_CHOICES);
        if (bsdf_has_non_delta(b)) {
            L += throughput * next_event_emitters(p, b, sampler_2d(numbers, vertex + RS_VERTEX_EMITTER), rays);
            if (environment_emits() && environment_has_map())
                L += throughput * next_event_environment(p, b, sampler_2d(numbers, vertex + RS_VERTEX_ENVIRONMENT), rays);
            L += throughput * next_event_punctual(p, b, rays);
        }

        BsdfSample bs;
        vec3 u = vec3(choices.x, sampler_2d(numbers, vertex + RS_VERTEX_BSDF_DIRECTION));
        if (!bsdf_sample(b, p.wo, u, bs))
            break;
        throughput *= bs.weight;
        eta_scale *= bs.eta * bs.eta;
        float survival = min(max(throughput.x, max(throughput.y, throughput.z)) * eta_scale, 0.95);
        if (!(survival > 0.0))
            break;
        if (segments >= frame.path.y) {
            if (choices.y >= survival)
                break;
            throughput /= survival;
        }
        direction = normalize(to_world(p.frame, bs.wi));
        origin = scatter_origin(p, direction);
        media = medium_beyond(media, m, s.material, s.front_face, s.geometric_normal, direction);
        full_weight = bs.delta;
        bsdf_pdf_previous = bs.pdf;
    }
    return L;
}

#include "lib/integrator_main.glsl"
