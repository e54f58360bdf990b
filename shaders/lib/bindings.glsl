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
layout(std430, set = 0, binding = RS_BINDING_FRAME) readonly buffer FrameBlock { FrameParams frame; };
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

#endif
