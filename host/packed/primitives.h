// The analytic shapes of the scene model as records of the GPU primitive array (shared/layout.h, Triangle),
// and what the emitter table needs to know about any primitive.
#pragma once

#include "scene/scene.h"
#include "shared/layout.h"

namespace rs {

// The record of shape `s` (its kind in flags; see layout.h for where centre, radius and axes go).
gpu::Triangle to_gpu_primitive(const Shape& s);

// Surface area in m^2 of a primitive of any kind (0 for a degenerate one): a triangle's, 4 pi r^2 for a
// sphere, 4 |u x v| for a parallelogram, pi |u x v| for an ellipse.
float primitive_area(const gpu::Triangle& primitive);

} // namespace rs
