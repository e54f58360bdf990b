// Per-vertex tangents for normal mapping, generated the way MikkTSpace does (M. Mikkelsen, "Simulation of
// Wrinkled Surfaces Revisited", MSc thesis, University of Copenhagen, 2008; the reference implementation's
// default settings), so that normal maps baked against MikkTSpace tangents (Blender, Substance, xNormal and
// what glTF 2.0 3.7.2.1 asks for when TANGENT is absent) shade as they were baked:
//
//  1. Vertices with identical position, normal and texture coordinate are one vertex (MikkTSpace welds
//     them whatever their indices).
//  2. Each triangle's tangent is dp/ds, from the derivatives of the texture coordinate s (its own
//     orientation from the sign of the texture-space area).
//  3. At each corner that tangent is projected onto the plane of the vertex normal, normalised, and weighted
//     by the corner's angle (between its two edges projected onto the same plane); a vertex sums the
//     corners of each orientation separately and normalises the sums.
//  4. A vertex used by triangles of both orientations (a mirrored UV seam) is split in two, one per
//     orientation, so that interpolation never mixes the frames.
//  5. A triangle without a texture-space area takes the tangent of its vertices from their other
//     triangles; a vertex with none at all gets an arbitrary tangent perpendicular to its normal.
//
// Handedness: glTF's texture coordinate t grows downwards in the image, while normal maps keep +Y (green)
// up, so the bitangent B = w * cross(N, T) (3.7.2.1) must point along -dp/dt. MikkTSpace is therefore run on
// (s, 1 - t), as exporters that flip t for glTF do: a triangle whose (s, t) winds clockwise, the usual
// unmirrored case, gets w = +1, a mirrored one w = -1.
//
// Not modelled: MikkTSpace also separates fans of one vertex that no edge connects (bow-tie vertices) and
// orders its output by its own quad triangulation; on manifold triangle meshes the results agree.
#pragma once

#include <cstddef>
#include <cstdint>

#include "scene/scene.h"

namespace rs {

// Gives the vertices [first_vertex, end) of `mesh`, used only by triangles [first_triangle, end), tangents
// from texture coordinate set `texcoord_set` (0 or 1), splitting vertices as above: split copies are
// appended to every per-vertex array and the triangles renumbered. mesh.tangents is first resized to one
// per position (zeros, "no tangent", for earlier vertices). A mesh without that set gets no tangents.
void generate_tangents(Mesh& mesh, std::size_t first_vertex, std::size_t first_triangle, std::uint32_t texcoord_set);

} // namespace rs
