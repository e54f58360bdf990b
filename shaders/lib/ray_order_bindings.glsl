// The bindings and push constants the three passes of the ray reordering share (shared/ray_order.h).
#ifndef RAYSTACK_LIB_RAY_ORDER_BINDINGS_GLSL
#define RAYSTACK_LIB_RAY_ORDER_BINDINGS_GLSL

#include "shared/ray_order.h"
#include "shared/trace_layout.h"

layout(std430, set = 0, binding = RS_ORDER_BINDING_RAYS) readonly buffer OrderRayBlock { TraceRay order_rays[]; };
layout(std430, set = 0, binding = RS_ORDER_BINDING_CELLS) buffer OrderCellBlock { uint order_cells[]; };
layout(std430, set = 0, binding = RS_ORDER_BINDING_ORDER) buffer OrderSlotBlock { uint order_slots[]; };
layout(std430, set = 0, binding = RS_ORDER_BINDING_RANKS) buffer OrderRankBlock { uvec2 order_ranks[]; };
layout(std430, set = 0, binding = RS_ORDER_BINDING_SORTED) writeonly buffer OrderSortedBlock { TraceRay order_sorted[]; };
layout(push_constant) uniform OrderBlock { OrderParams order; };

#endif
