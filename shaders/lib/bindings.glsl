// The descriptor set every integrator reads: the buffers of shaders/shared/layout.h.
#ifndef RAYSTACK_LIB_BINDINGS_GLSL
#define RAYSTACK_LIB_BINDINGS_GLSL

#include "shared/layout.h"
#include "shared/texture_layout.h"
// Nodes, triangles, shading normals and texture coordinates: read through load_node() etc. (windows).
#include "lib/storage_windows.glsl"

// The frame's constants as a storage buffer, not a uniform buffer: Mesa 22.3's lavapipe inlines the values of
// uniform buffers that loops and branches depend on and rebuilds the kernel each time the pipeline is bound,
// which without a writable shader cache made renders 4-20x slower (docs/benchmarks.md, third session).
layout(std430, set = 0, binding = RS_BINDING_FRAME) readonly buffer FrameBlock { FrameParams frame_constants; };
// Every shader reads the frame's constants from this copy, which each main makes first (load_frame). Mesa
// 22.3's lavapipe loads from a storage buffer lane by lane, in a loop over the active lanes, wherever a
// branch may have switched some lanes off, even at an address all lanes share; before any branch it loads
// once for the whole subgroup. Read in place, the path kernel's 17 frame reads inside its loops took 5% of
// its time (docs/benchmarks.md, 2026-12-25 second session).
FrameParams frame;
void load_frame() { frame = frame_constants; }
layout(std430, set = 0, binding = RS_BINDING_MATERIALS) readonly buffer MaterialBlock { Material materials[]; };
layout(std430, set = 0, binding = RS_BINDING_LIGHTS) readonly buffer LightBlock { Light lights[]; };
layout(std430, set = 0, binding = RS_BINDING_ACCUMULATION) buffer AccumulationBlock { vec4 accumulation[]; };
layout(std430, set = 0, binding = RS_BINDING_COUNTERS) buffer CounterBlock { RenderCounters counters; };
layout(std430, set = 0, binding = RS_BINDING_EMITTERS) readonly buffer EmitterBlock { Emitter emitters[]; };
layout(std430, set = 0, binding = RS_BINDING_ENVIRONMENT) readonly buffer EnvironmentBlock { vec4 environment_map[]; };
layout(std430, set = 0, binding = RS_BINDING_TEXTURES) readonly buffer TextureRecordBlock { TextureRecord texture_records[]; };
layout(std430, set = 0, binding = RS_BINDING_TEXELS) readonly buffer TexelBlock { uint texels[]; };
layout(std430, set = 0, binding = RS_BINDING_INSTANCES) readonly buffer InstanceBlock { Instance instances[]; };
layout(push_constant) uniform DispatchBlock { DispatchParams dispatch; };

// The materials and emitters again as RGBA32UI texels (RS_MATERIAL_TEXELS and RS_EMITTER_TEXELS per record),
// read instead of the storage buffers where the nodes and triangles are (rs_texel_arrays, shared/
// storage_windows.h): lavapipe fetches them with gathers where a storage buffer is read lane by lane. Every
// shader reads them through load_material and load_emitter.
layout(set = 0, binding = RS_BINDING_MATERIALS_TEXELS) uniform utextureBuffer material_texels;
layout(set = 0, binding = RS_BINDING_EMITTERS_TEXELS) uniform utextureBuffer emitter_texels;

// The members texel by texel, in the order shared/storage_windows.h asserts on the host. A member the caller
// does not use costs nothing: the compiler drops its fetch.
Material load_material(uint i)
{
    if (!rs_texel_arrays)
        return materials[i];
    const int t = int(i * RS_MATERIAL_TEXELS);
    Material m;
    m.ambient = uintBitsToFloat(texelFetch(material_texels, t));
    m.diffuse = uintBitsToFloat(texelFetch(material_texels, t + 1));
    m.specular = uintBitsToFloat(texelFetch(material_texels, t + 2));
    m.emission = uintBitsToFloat(texelFetch(material_texels, t + 3));
    m.reflection = uintBitsToFloat(texelFetch(material_texels, t + 4));
    m.transmission = uintBitsToFloat(texelFetch(material_texels, t + 5));
    m.base_color = uintBitsToFloat(texelFetch(material_texels, t + 6));
    m.pbr = uintBitsToFloat(texelFetch(material_texels, t + 7));
    m.specular_color = uintBitsToFloat(texelFetch(material_texels, t + 8));
    m.checker = uintBitsToFloat(texelFetch(material_texels, t + 9));
    m.flags = texelFetch(material_texels, t + 10);
    m.textures = texelFetch(material_texels, t + 11);
    m.volume = uintBitsToFloat(texelFetch(material_texels, t + 12));
    m.clearcoat = uintBitsToFloat(texelFetch(material_texels, t + 13));
    m.clearcoat_textures = texelFetch(material_texels, t + 14);
    return m;
}

Emitter load_emitter(uint i)
{
    if (!rs_texel_arrays)
        return emitters[i];
    const uvec4 e = texelFetch(emitter_texels, int(i));
    return Emitter(e.x, uintBitsToFloat(e.y), uintBitsToFloat(e.z), uintBitsToFloat(e.w));
}

#endif
