// Which optional features the traversal and the integrators need for the scene they render: specialization constants
// (shared/layout.h RS_SPEC_*) that the host sets from the packed scene (integrator_specialization,
// host/packed/packed_scene.h), true by default so that a kernel without them is right for every scene. A
// stage switched off is removed before the driver compiles the kernel; on lavapipe, which runs both sides of
// every branch under an execution mask, that is what makes an unused stage free (docs/benchmarks.md).
#ifndef RAYSTACK_LIB_SCENE_FEATURES_GLSL
#define RAYSTACK_LIB_SCENE_FEATURES_GLSL

#include "shared/layout.h"

// The traversal's (lib/traverse.glsl), which the integrators' stages use too.
layout(constant_id = RS_SPEC_TWO_LEVEL) const bool rs_two_level = true;
layout(constant_id = RS_SPEC_HIT_FILTER) const bool rs_hit_filter = true;
layout(constant_id = RS_SPEC_CULL_BACK_FACES) const bool rs_cull_back_faces = true;
layout(constant_id = RS_SPEC_ANALYTIC) const bool rs_analytic = true;
layout(constant_id = RS_SPEC_WHILE_WHILE) const bool rs_while_while = false; // a loop shape: either is right
// The integrators' stages.
layout(constant_id = RS_SPEC_TEXTURES) const bool rs_textures = true;
layout(constant_id = RS_SPEC_CLEARCOAT) const bool rs_clearcoat = true;
layout(constant_id = RS_SPEC_VOLUMES) const bool rs_volumes = true;
layout(constant_id = RS_SPEC_ENVIRONMENT_MAP) const bool rs_environment_map = true;
layout(constant_id = RS_SPEC_EMITTERS) const bool rs_emitters = true;
layout(constant_id = RS_SPEC_PUNCTUAL) const bool rs_punctual = true;
layout(constant_id = RS_SPEC_NON_LAMBERT) const bool rs_non_lambert = true;

#endif
