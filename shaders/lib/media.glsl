// The media a path travels through (KHR_materials_volume): a small stack of the volumes it is inside, and
// the Beer-Lambert transmittance of a segment through the innermost one.
//
// A volume material (Material::volume.w > 0) bounds a closed mesh whose outward (front) faces meet the
// medium around it. A path enters the volume when it leaves one of its surfaces through a front face into
// the far side (the sampled direction against the geometric normal of the side it arrived from), and leaves
// it likewise through a back face. The camera is taken to be outside every volume (in vacuum). Volumes
// nest up to RS_MEDIUM_STACK_SIZE deep; a deeper one is not tracked (its inside absorbs as the innermost
// tracked one does), and leaving a volume the stack does not hold changes nothing.
//
// The medium only absorbs (no scattering): along a distance d it transmits T = exp(-sigma_a d) per channel,
// with sigma_a = -ln(attenuationColor) / attenuationDistance in m^-1 (the extension's definition, computed
// on the host, host/scene/material.cpp), so that white light becomes attenuationColor after
// attenuationDistance. The index of refraction on either side stays the BSDF's business (shared/bsdf.h:
// vacuum outside, the ior inside).
#ifndef RAYSTACK_LIB_MEDIA_GLSL
#define RAYSTACK_LIB_MEDIA_GLSL

#include "lib/bindings.glsl"
#include "lib/scene_features.glsl"

const uint RS_MEDIUM_STACK_SIZE = 4u;

struct MediumStack {
    uint material[RS_MEDIUM_STACK_SIZE]; // the volumes' materials, outermost first
    uint depth;                          // how many entries are valid; 0 in vacuum
    vec3 absorption;                     // sigma_a of the innermost, m^-1 (0 in vacuum)
};

MediumStack medium_vacuum()
{
    MediumStack st;
    for (uint i = 0u; i < RS_MEDIUM_STACK_SIZE; ++i)
        st.material[i] = 0u;
    st.depth = 0u;
    st.absorption = vec3(0.0);
    return st;
}

bool is_volume(Material m) { return m.volume.w > 0.0; }

// The stack after a ray crosses the surface of volume material `material`: into it through a front face,
// out of it through a back face.
MediumStack medium_crossed(MediumStack st, uint material, bool front_face)
{
    if (front_face) {
        if (st.depth < RS_MEDIUM_STACK_SIZE) {
            st.material[st.depth] = material;
            ++st.depth;
        }
    } else {
        for (uint k = st.depth; k > 0u; --k) {
            if (st.material[k - 1u] != material)
                continue;
            for (uint j = k - 1u; j + 1u < st.depth; ++j)
                st.material[j] = st.material[j + 1u];
            --st.depth;
            break;
        }
    }
    st.absorption = st.depth > 0u ? max(load_material(st.material[st.depth - 1u]).volume.rgb, vec3(0.0)) : vec3(0.0);
    return st;
}

// The stack for a ray that leaves a surface of material m (the hit's `front_face`, geometric normal ng on
// the side the path arrived from) along d: changed only when d goes through a volume's surface.
MediumStack medium_beyond(MediumStack st, Material m, uint material, bool front_face, vec3 ng, vec3 d)
{
    if (rs_volumes && is_volume(m) && dot(d, ng) < 0.0)
        return medium_crossed(st, material, front_face);
    return st;
}

// Beer-Lambert transmittance exp(-sigma_a d) of a segment of length d (metres; infinite for rays that
// leave the scene). The length is bounded so that a clear channel (sigma_a 0) gives 1, never 0 x inf.
vec3 medium_transmittance(vec3 absorption, float distance)
{
    if (!rs_volumes)
        return vec3(1.0);
    return exp(-absorption * min(distance, 1e30));
}

#endif
