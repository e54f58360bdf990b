// The one definition of every structure that the host writes and the shaders read.
//
// This file is valid C++ (host side, with glm standing in for GLSL's vector types) and valid GLSL 4.60
// (included by the compute shaders). Every member is a 4-byte scalar, a vec3 followed by a 4-byte scalar,
// or a vec4/uvec4, so that the std430 (storage buffer) and std140 (uniform buffer) offsets equal the C++
// offsets; the static_asserts at the end check this on the host.
//
// Conventions: world space is glTF's (right-handed, +Y up, metres). Directions stored here are unit
// vectors. Radiance is in W sr^-1 m^-2 per RGB channel (linear Rec.709 primaries), point-light intensity
// in W sr^-1 (glTF's candela, taken as radiometric), directional irradiance in W m^-2 (glTF's lux).
#ifndef RAYSTACK_SHADERS_SHARED_LAYOUT_H
#define RAYSTACK_SHADERS_SHARED_LAYOUT_H

#include "shared/lang.h"

#ifdef __cplusplus
#include <cstddef>
namespace rs::gpu {
#endif

// Descriptor set 0 bindings, shared by every integrator.
RS_CONST(uint, RS_BINDING_FRAME, 0u);        // FrameParams, a read-only storage buffer (lib/bindings.glsl)
RS_CONST(uint, RS_BINDING_NODES, 1u);        // WideBvhNode[]
RS_CONST(uint, RS_BINDING_TRIANGLES, 2u);    // Triangle[] in BVH leaf order
RS_CONST(uint, RS_BINDING_SHADING, 3u);      // TriangleShading[] in the same order
RS_CONST(uint, RS_BINDING_MATERIALS, 4u);    // Material[]
RS_CONST(uint, RS_BINDING_LIGHTS, 5u);       // Light[]
RS_CONST(uint, RS_BINDING_ACCUMULATION, 6u); // vec4[] per pixel: rgb radiance sum, w sample count
RS_CONST(uint, RS_BINDING_COUNTERS, 7u);     // RenderCounters
RS_CONST(uint, RS_BINDING_EMITTERS, 8u);     // Emitter[]
RS_CONST(uint, RS_BINDING_ENVIRONMENT, 9u);  // vec4[]: the environment map and its sampling tables (EnvironmentMap)
RS_CONST(uint, RS_BINDING_TEXTURES, 10u);    // TextureRecord[] (shared/texture_layout.h)
RS_CONST(uint, RS_BINDING_TEXELS, 11u);      // uint[]: RGBA8 texels of every texture
RS_CONST(uint, RS_BINDING_TEXCOORDS, 12u);   // TriangleTexcoords[] in the leaf order of Triangle[]
RS_CONST(uint, RS_BINDING_INSTANCES, 13u);   // Instance[]: the placements of the two-level BVH (docs/instancing.md)
RS_CONST(uint, RS_BINDING_NODES_TEXELS, 14u);     // WideBvhNode[] again, as RGBA32UI texels (storage_windows.h)
RS_CONST(uint, RS_BINDING_TRIANGLES_TEXELS, 15u); // Triangle[] again, as RGBA32UI texels
RS_CONST(uint, RS_BINDING_MATERIALS_TEXELS, 16u); // Material[] again, as RGBA32UI texels
RS_CONST(uint, RS_BINDING_EMITTERS_TEXELS, 17u);  // Emitter[] again, as RGBA32UI texels
RS_CONST(uint, RS_BINDING_COUNT, 18u);

// Compute workgroup size of every integrator: 8x8 = 64 invocations, a multiple of lavapipe's 8-wide and
// NVIDIA's 32-wide subgroups.
RS_CONST(uint, RS_WORKGROUP_SIZE_X, 8u);
RS_CONST(uint, RS_WORKGROUP_SIZE_Y, 8u);

// The deepest binary BVH (root = 1) the builder makes, and the stack of the host's binary traversal: a node is
// pushed only for the farther child, so that stack holds at most the tree depth. The two levels of an
// instanced scene share it (their depths together at most RS_BVH_STACK_SIZE + 2, host/packed/instancing.cpp).
RS_CONST(uint, RS_BVH_STACK_SIZE, 64u);
// The stack of the GPU's traversal of the 4-wide BVH (WideBvhNode below), which pushes up to three children
// per node. Collapsing every second binary level (host/bvh/wide_bvh.h) makes a wide node out of at most
// two levels, so a path through i binary inner nodes crosses at most ceil(i / 2) wide nodes and pushes at
// most 3 ceil(i / 2) entries; with i_top + i_bottom <= 64 over the two levels that is at most 3 x 33.
RS_CONST(uint, RS_WIDE_BVH_STACK_SIZE, 99u);

// Specialization constant IDs (Vulkan 1.2 spec 10.8) of the traversal (lib/traverse.glsl), booleans that the
// host sets from the packed scene (traversal_specialization, host/packed/packed_scene.h). A scene without
// instances, without hit-filtered primitives or without analytic shapes gets a kernel with that code removed
// before the driver compiles it: on lavapipe the alpha hook alone (an inlined texture fetch) made every ray
// 2-5x slower (docs/benchmarks.md), though it never ran. Shaders that do not traverse ignore them.
RS_CONST(uint, RS_SPEC_TWO_LEVEL, 0u);  // the BVH has a top level over instances (docs/instancing.md)
RS_CONST(uint, RS_SPEC_HIT_FILTER, 1u); // some primitive is RS_TRIANGLE_HIT_FILTERED (an alpha mode)
RS_CONST(uint, RS_SPEC_ANALYTIC, 2u);   // some primitive is not a triangle (RS_PRIMITIVE_KIND_MASK)
// The same for the integrators' optional stages (lib/scene_features.glsl, integrator_specialization): lavapipe
// runs both sides of a branch under an execution mask, so a stage the scene cannot reach still costs its
// instructions on every sample unless it is compiled out.
RS_CONST(uint, RS_SPEC_TEXTURES, 3u);   // some material has a texture
RS_CONST(uint, RS_SPEC_CLEARCOAT, 4u);  // some material has a clear coat
RS_CONST(uint, RS_SPEC_VOLUMES, 5u);    // some material is a volume (KHR_materials_volume)
RS_CONST(uint, RS_SPEC_ENVIRONMENT_MAP, 6u); // the environment is an image, not a constant colour
RS_CONST(uint, RS_SPEC_EMITTERS, 7u);   // the emitter table is not empty
RS_CONST(uint, RS_SPEC_PUNCTUAL, 8u);   // some light is a point, spot or directional light
RS_CONST(uint, RS_SPEC_NON_LAMBERT, 9u); // some material has metal, transmission or a specular layer (path.comp)
// The traversal's loop shape (lib/traverse.glsl): inner nodes in a loop of their own, for scenes of at most
// small_scene_primitives (host/bvh/bvh.h), whose small leaves make lanes alternate between nodes and leaves,
// where the nodes are read as texel arrays (render/storage_windows.cpp, specialization_with).
RS_CONST(uint, RS_SPEC_WHILE_WHILE, 10u);
// Some primitive is RS_TRIANGLE_CULL_BACK_FACES (lib/traverse.glsl). Apart from the alpha filter, whose coin
// and material reads every candidate intersection would pay for on lavapipe, used or not.
RS_CONST(uint, RS_SPEC_CULL_BACK_FACES, 11u);
RS_CONST(uint, RS_SPEC_COUNT, 12u);

// A flattened BVH node, 32 bytes, depth-first order: an inner node's first child is the next node.
//   count == 0: inner node, `first` is the index of the second child.
//   count  > 0: leaf, triangles [first, first + count) of the leaf-ordered triangle array.
struct BvhNode {
    vec3 bounds_min;
    uint first;
    vec3 bounds_max;
    uint count;
};

// The BVH as the GPU walks it, 112 bytes per node: a 4-wide BVH collapsed from the binary one above
// (host/bvh/wide_bvh.h). A node holds the boxes of its two to four children as one vec4 per bound and axis,
// child i in component i, so that one visit tests four boxes in one pass of vector arithmetic with one
// 112-byte load (shared/intersect.h, intersect_child_boxes): on lavapipe the loads and the loop around
// a slab test cost more than its arithmetic (docs/benchmarks.md, "Where lavapipe loses"). A child word is
//   RS_WIDE_EMPTY:           no child in this slot (its box is never tested);
//   RS_WIDE_LEAF bit clear:  the index of an inner WideBvhNode;
//   RS_WIDE_LEAF bit set:    a leaf, primitives [first, first + count) of Triangle[], with first in the
//                            bits of RS_WIDE_LEAF_FIRST_MASK and count - 1 above RS_WIDE_LEAF_COUNT_SHIFT;
//                            in the top level of an instanced scene, first is an Instance[] index, count 1.
struct WideBvhNode {
    vec4 lo_x;
    vec4 hi_x;
    vec4 lo_y;
    vec4 hi_y;
    vec4 lo_z;
    vec4 hi_z;
    uvec4 child;
};
RS_CONST(uint, RS_WIDE_LEAF, 0x80000000u);
RS_CONST(uint, RS_WIDE_EMPTY, 0xFFFFFFFFu);
RS_CONST(uint, RS_WIDE_LEAF_COUNT_SHIFT, 27u);
RS_CONST(uint, RS_WIDE_LEAF_FIRST_MASK, 0x07FFFFFFu); // first < 2^27 (and first + count <= 2^27, so that no
                                                      // leaf word equals RS_WIDE_EMPTY)
RS_CONST(uint, RS_WIDE_LEAF_MAX_COUNT, 16u);

// A primitive as the traversal loop reads it, 48 bytes: a triangle's three world-space vertices, or an
// analytic shape (flags & RS_PRIMITIVE_KIND_MASK, intersected by its implicit equation, shared/intersect_shapes.h):
//   RS_PRIMITIVE_SPHERE: v0 centre, v1.x radius.
//   RS_PRIMITIVE_PLANE:  a rectangle centre + a v1 + b v2, |a|, |b| <= 1 (v1, v2: half-edge vectors).
//   RS_PRIMITIVE_DISK:   an ellipse centre + a v1 + b v2, a^2 + b^2 <= 1 (v1, v2: half axes).
// Flat shapes face normalize(cross(v1, v2)), like a triangle's counter-clockwise front.
struct Triangle {
    vec3 v0;
    uint material; // index into Material[]
    vec3 v1;
    uint source;   // index of the triangle in the scene's flattened order, for tests and picking
    vec3 v2;
    uint flags;    // RS_TRIANGLE_* bits
};
RS_CONST(uint, RS_TRIANGLE_HAS_NORMALS, 1u);
RS_CONST(uint, RS_TRIANGLE_HIT_FILTERED, 2u); // its material's alpha mode is MASK or BLEND: the traversal
                                              // asks lib/hit_filter.glsl whether a hit exists
RS_CONST(uint, RS_TRIANGLE_CULL_BACK_FACES, 4u); // a triangle whose material culls back faces (glTF
                                                 // doubleSided false): intersections seen from behind are
                                                 // no hits (shared/hit_filter.h, back_face_culled)
RS_CONST(uint, RS_PRIMITIVE_KIND_MASK, 0xF0u);
RS_CONST(uint, RS_PRIMITIVE_TRIANGLE, 0x00u);
RS_CONST(uint, RS_PRIMITIVE_SPHERE, 0x10u);
RS_CONST(uint, RS_PRIMITIVE_PLANE, 0x20u);
RS_CONST(uint, RS_PRIMITIVE_DISK, 0x30u);

// Per-vertex data only the shading stage reads, 48 bytes: unit shading normals (w unused).
struct TriangleShading {
    vec4 n0;
    vec4 n1;
    vec4 n2;
};

// The material record every loader's material maps into (host/scene/material.h documents the mapping).
// One record serves every integrator: the classic coefficients (ka, kd, ks, q, k_refl, k_trans) for
// raycast and whitted, the glTF metallic-roughness parameters for the path tracer.
struct Material {
    vec4 ambient;        // rgb: ka, ambient reflectance; w unused
    vec4 diffuse;        // rgb: kd, diffuse reflectance; w: Phong exponent q
    vec4 specular;       // rgb: ks, specular reflectance; w unused
    vec4 emission;       // rgb: emitted radiance, W sr^-1 m^-2; w unused
    vec4 reflection;     // rgb: k_refl, mirror reflection coefficient; w: glossy lobe exponent (0 = perfect mirror)
    vec4 transmission;   // rgb: k_trans, transmission coefficient; w: index of refraction of the inside
    vec4 base_color;     // rgb: glTF baseColor (linear); w: alpha
    vec4 pbr;            // x: metallic, y: perceptual roughness (alpha = roughness^2), z: specular factor,
                         // w: transmission factor
    vec4 specular_color; // rgb: KHR_materials_specular specularColorFactor; w: Schlick F0 for whitted's
                         // Fresnel mode, < 0 means from the ior
    vec4 checker;        // rgb: second colour of a procedural checkerboard; w: cell size in world units, 0 = none
    uvec4 flags;         // x: RS_MATERIAL_* bits; y: alphaCutoff as float bits (RS_MATERIAL_ALPHA_MASK); z, w unused
    uvec4 textures;      // TextureRecord indices, RS_TEXTURE_NONE (0xFFFFFFFF) for none: x baseColor,
                         // y metallicRoughness, z normal, w emissive (shaders/lib/textures.glsl)
    vec4 volume;         // KHR_materials_volume (docs/materials.md): rgb: absorption coefficient sigma_a, m^-1,
                         // -ln(attenuationColor) / attenuationDistance (0: clear); w: thicknessFactor, > 0 for
                         // a volume (native-format solids: 1), 0 for none (the path tracer measures path
                         // lengths itself; the thickness only says that the mesh encloses a medium)
    vec4 clearcoat;      // KHR_materials_clearcoat: x: clearcoatFactor (0: no coat), y: clearcoatRoughness
                         // (alpha = roughness^2); z, w unused (the normal texture's scale is in its record)
    uvec4 clearcoat_textures; // TextureRecord indices as in `textures`: x clearcoatTexture (R),
                              // y clearcoatRoughnessTexture (G), z clearcoatNormalTexture; w the
                              // KHR_materials_transmission transmissionTexture (R), in this vector for space
};
RS_CONST(uint, RS_MATERIAL_DOUBLE_SIDED, 1u); // both faces emit and shade as front faces (glTF doubleSided)
RS_CONST(uint, RS_MATERIAL_FRESNEL, 2u);      // whitted mixes reflection and refraction by Schlick's F
RS_CONST(uint, RS_MATERIAL_THIN_WALLED, 4u);  // transmission without KHR_materials_volume: no bending
RS_CONST(uint, RS_MATERIAL_ALPHA_MASK, 8u);   // glTF alphaMode MASK: no hit where alpha < alphaCutoff (flags.y)
RS_CONST(uint, RS_MATERIAL_ALPHA_BLEND, 16u); // glTF alphaMode BLEND: a hit exists with probability alpha
RS_CONST(uint, RS_MATERIAL_CULL_BACK_FACES, 32u); // glTF doubleSided false (3.9.6): back faces are culled

// One placement of a bottom-level BVH (BLAS) in a two-level BVH, 112 bytes (docs/instancing.md). The top-level
// nodes are BvhNodes whose leaves hold exactly one instance (`first` indexes Instance[]); a BLAS is a subtree
// of the same node array with absolute child and primitive indices, whose primitives are in its object
// space. Instance 0 is the world BLAS (every primitive that is not instanced, in world space) with the
// identity transform. Transforms are affine 3x4 matrices as three rows: p' = (dot(r0, (p, 1)), dot(r1, (p, 1)),
// dot(r2, (p, 1))). Rays are not renormalised in object space, so t is the same in both spaces.
struct Instance {
    vec4 world_to_object[3]; // rows of the inverse; their 3x3 part, transposed, also maps normals to world
    vec4 object_to_world[3]; // rows of the placement
    uvec4 blas;              // x: root node of its BLAS (BvhNode[] on the host, WideBvhNode[] on the GPU);
                             // y: its first primitive in Triangle[]; z: its primitive count;
                             // w: the Scene mesh index (RS_INSTANCE_WORLD for instance 0)
};
RS_CONST(uint, RS_INSTANCE_WORLD, 0xFFFFFFFFu);

// An emissive primitive, for sampling light sources by their power (next-event estimation, soft
// shadows). The table lists every primitive whose material emits, grouped by material and in scene order
// (Triangle::source) within a material, so that the primitives of one area light (which owns its material)
// are contiguous and the table does not depend on the BVH (host/packed/packed_scene.cpp, build_emitters).
struct Emitter {
    uint primitive; // index into Triangle[]
    float cdf;      // probability of choosing this emitter or one before it (the last is 1)
    float pmf;      // probability of choosing this emitter: its power over the total
    float area;     // m^2
};

RS_CONST(uint, RS_LIGHT_POINT, 0u);
RS_CONST(uint, RS_LIGHT_SPOT, 1u);
RS_CONST(uint, RS_LIGHT_DIRECTIONAL, 2u);
RS_CONST(uint, RS_LIGHT_AREA, 3u); // emitter table entries [kind.y, kind.y + kind.z); intensity is 0, so
                                   // loops over punctual lights add nothing for it

// A punctual light, 80 bytes (KHR_lights_punctual semantics).
struct Light {
    vec4 position;  // xyz: world position (point, spot); w: range, 0 = infinite
    vec4 direction; // xyz: unit direction the light travels (spot, directional); w unused
    vec4 intensity; // rgb: colour x intensity, W sr^-1 (point, spot) or W m^-2 (directional); w unused
    vec4 cone;      // spot: x = cos(outer cone angle), y = 1 / max(cos(inner) - cos(outer), 1e-4)
    uvec4 kind;     // x: RS_LIGHT_*; area lights: y first emitter, z emitter count
};

// Per-render constants (uniform buffer).
struct FrameParams {
    vec4 camera_origin;  // xyz: world position of the pinhole
    vec4 camera_right;   // xyz: world right axis scaled by tan(yfov / 2) * aspect
    vec4 camera_up;      // xyz: world up axis scaled by tan(yfov / 2)
    vec4 camera_forward; // xyz: unit viewing direction (the camera's -Z)
    vec4 ambient;        // rgb: ambient intensity the ka term is multiplied with; w unused
    vec4 lens;           // x: thin-lens aperture radius (0 = pinhole), y: focus distance, metres; z: the spread
                         // angle of one pixel, atan(2 tan(yfov / 2) / height), radians: the ray cones of texture
                         // mip levels (docs/textures.md); w unused
    uvec4 image;         // x: width, y: height, z: light count, w: triangle count
    uvec4 options;       // x: seed, y: RS_FRAME_* flags, z: emitter count, w: instance count, 0 for a single-level
                         // BVH (nodes[0] the root over Triangle[]); > 0: nodes[0] is the top level over Instance[]
    vec4 environment;    // rgb: constant radiance of rays that leave the scene (Scene::environment.color), which
                         // scales the map when there is one; w: the map's rotation about +Y, radians
    uvec4 tracing;       // x: max depth (camera rays 0), y: shadow rays per area light and hit,
                         // z: glossy rays per camera-ray hit; w unused
    vec4 tracing_limits; // x: min contribution (luminance of a ray's weight below which it is not traced)
    uvec4 path;          // path tracer: x: max path length in segments (the camera ray is 1), y: the path length
                         // from which Russian roulette runs; z, w: environment map width and height (0: no map)
    vec4 path_lights;    // x: 1 / the emitters' total power as build_emitters weighs it (sum of luminance x area),
                         // 0 without emitters: the density per unit area of an emitter point is luminance(Le) x this
};
RS_CONST(uint, RS_FRAME_JITTER, 1u); // jitter sample positions over the pixel (box filter)
// The path tracer draws its numbers from the Owen-scrambled Sobol sampler (lib/sampler.glsl), not
// independently.
RS_CONST(uint, RS_FRAME_LOW_DISCREPANCY, 2u);

// Per-dispatch values (push constants): which tile and which samples.
struct DispatchParams {
    uvec4 tile;    // x, y: first pixel; z, w: tile width and height
    uvec4 samples; // x: index of the first sample; y: samples per pixel in this dispatch
};

// Statistics the shaders count with atomics. 64-bit counts are kept as (low, high) pairs because 64-bit
// atomics are optional in Vulkan 1.2.
struct RenderCounters {
    uvec4 rays;      // x, y: rays traced (low, high word); z, w unused
    uvec4 nonfinite; // x: samples whose radiance was NaN or infinite (dropped, not accumulated); y: invocations
                     // whose sample loop the driver cut short (lavapipe's loop limiter, integrator_main.glsl)
    uvec4 dropped;   // x, y: ray-tree branches dropped because the ray stack was full (low, high word)
};

#ifdef __cplusplus
static_assert(sizeof(RenderCounters) == 48 && offsetof(RenderCounters, dropped) == 32);
static_assert(sizeof(BvhNode) == 32 && offsetof(BvhNode, first) == 12 && offsetof(BvhNode, bounds_max) == 16 &&
              offsetof(BvhNode, count) == 28);
static_assert(sizeof(WideBvhNode) == 112 && offsetof(WideBvhNode, hi_x) == 16 && offsetof(WideBvhNode, lo_z) == 64 &&
              offsetof(WideBvhNode, child) == 96);
static_assert(sizeof(Triangle) == 48 && offsetof(Triangle, material) == 12 && offsetof(Triangle, v1) == 16 &&
              offsetof(Triangle, source) == 28 && offsetof(Triangle, v2) == 32 && offsetof(Triangle, flags) == 44);
static_assert(sizeof(TriangleShading) == 48);
static_assert(sizeof(Material) == 240 && offsetof(Material, emission) == 48 && offsetof(Material, flags) == 160 &&
              offsetof(Material, textures) == 176 && offsetof(Material, volume) == 192 &&
              offsetof(Material, clearcoat) == 208 && offsetof(Material, clearcoat_textures) == 224);
static_assert(sizeof(Instance) == 112 && offsetof(Instance, object_to_world) == 48 && offsetof(Instance, blas) == 96);
static_assert(sizeof(Emitter) == 16);
static_assert(sizeof(Light) == 80 && offsetof(Light, kind) == 64);
static_assert(sizeof(FrameParams) == 208 && offsetof(FrameParams, image) == 96 && offsetof(FrameParams, options) == 112 &&
              offsetof(FrameParams, environment) == 128 && offsetof(FrameParams, tracing) == 144 &&
              offsetof(FrameParams, tracing_limits) == 160 &&
              offsetof(FrameParams, path) == 176 && offsetof(FrameParams, path_lights) == 192);
static_assert(sizeof(DispatchParams) == 32);
} // namespace rs::gpu
#endif
#endif
