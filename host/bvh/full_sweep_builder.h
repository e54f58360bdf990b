// The quality reference for the binned builder: exact SAH at every node. Callers reach it through
// build_bvh with BvhBuildOptions::builder = BvhBuilder::full_sweep; this header is bvh_builder.cpp's.
#pragma once

#include <span>

#include "bvh/bvh.h"

namespace rs {

// The same contract as build_bvh (bvh.h): non-finite boxes left out, leaves of 1..max_leaf_size, depth at
// most max_depth (median splits take over where SAH would go deeper, std::length_error when even those
// cannot fit), the empty placeholder tree for no primitive. bins and threads are ignored: it is one thread.
Bvh build_bvh_full_sweep(std::span<const PrimitiveBox> boxes, const BvhBuildOptions& options);

} // namespace rs
