// The external batch formats of `raystack bench --mesh FILE --rays FILE`, so that another tracer can be
// given bit-identical input. All little-endian, no padding:
//   mesh (MSH1): "MSH1", u32 vertex count V, u32 triangle count T, V x f32 xyz, T x u32 three indices;
//   rays (RAY1): "RAY1", u32 count N, N x (f32 origin xyz, f32 direction xyz, f32 tnear, f32 tfar);
//   hits (HIT1, written by --out): "HIT1", u32 count N, N x (f32 t, u32 primitive), a miss being
//                (+infinity, 0xffffffff); an any-hit query writes (tfar, 0) for a ray that is blocked.
// Directions need not be unit length (t is in units of their length); tfar may be +infinity.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <vector>

#include <glm/glm.hpp>

#include "shared/trace_layout.h"

namespace rs::bench {

// A malformed or unreadable batch file; the message is one line naming the file, the place and the problem.
struct BatchFileError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct MeshFile {
    std::vector<glm::vec3> vertices;
    std::vector<glm::uvec3> triangles;
    std::vector<glm::vec3> soup() const; // three positions per triangle, in triangle order
};

// Throw BatchFileError for: a missing or unreadable file, a wrong magic, a size that does not match the
// counts (truncated or trailing bytes), an index out of range, a non-finite coordinate, a ray with a zero
// or non-finite direction, a negative or NaN tnear, a NaN tfar or tfar < tnear.
MeshFile read_mesh_file(const std::filesystem::path& path);
std::vector<gpu::TraceRay> read_ray_file(const std::filesystem::path& path);

// Written to a temporary name and renamed, so a failure never leaves a partial file. Throw BatchFileError.
void write_mesh_file(const std::filesystem::path& path, const MeshFile& mesh);
void write_ray_file(const std::filesystem::path& path, std::span<const gpu::TraceRay> rays);
void write_hit_file(const std::filesystem::path& path, std::span<const gpu::TraceHit> hits);
std::vector<gpu::TraceHit> read_hit_file(const std::filesystem::path& path);

// What the external batch prints of its hits: how many rays hit, and the sum of their distances in ray order
// (double precision; an any-hit query's blocked ray counts its tfar), the bench's JSON the same.
struct HitTotals {
    std::size_t hits = 0;
    double distance_sum = 0.0;
};
HitTotals hit_totals(std::span<const gpu::TraceHit> hits);

} // namespace rs::bench
