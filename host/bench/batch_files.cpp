#include "bench/batch_files.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <unistd.h>

namespace rs::bench {
namespace {

static_assert(std::endian::native == std::endian::little, "the batch formats are read by reinterpreting bytes");

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& path, const std::string& problem)
{
    throw BatchFileError(path.string() + ": " + problem);
}

std::vector<char> read_all(const fs::path& path)
{
    std::error_code error;
    if (!fs::is_regular_file(path, error))
        fail(path, fs::exists(path, error) ? "not a regular file" : "no such file");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        fail(path, "cannot be opened for reading");
    const std::uintmax_t size = fs::file_size(path, error);
    if (error)
        fail(path, "cannot read its size: " + error.message());
    std::vector<char> bytes(size);
    if (size > 0 && !in.read(bytes.data(), std::streamsize(size)))
        fail(path, "read failed");
    return bytes;
}

// Reads little-endian records from a byte buffer, failing with the file's name and the offset.
class Reader {
public:
    Reader(const fs::path& path, std::vector<char> bytes) : path_(path), bytes_(std::move(bytes)) {}
    void magic(const char (&expected)[5], const char* format)
    {
        if (bytes_.size() < 4 || std::memcmp(bytes_.data(), expected, 4) != 0)
            fail(path_, std::string("not a ") + format + " file (it does not start with \"" + expected + "\")");
        offset_ = 4;
    }
    std::uint32_t u32(const char* what)
    {
        if (offset_ + 4 > bytes_.size())
            fail(path_, std::string("truncated: the file ends before ") + what + " at byte " + std::to_string(offset_));
        std::uint32_t v;
        std::memcpy(&v, bytes_.data() + offset_, 4);
        offset_ += 4;
        return v;
    }
    // The records that follow must fill the rest of the file exactly.
    void expect_records(std::uint64_t count, std::uint64_t record_bytes, const char* what)
    {
        const std::uint64_t need = offset_ + count * record_bytes;
        if (bytes_.size() < need)
            fail(path_, "truncated: " + std::to_string(count) + " " + what + " need " + std::to_string(need) +
                            " bytes, the file has " + std::to_string(bytes_.size()));
    }
    void expect_end()
    {
        if (offset_ != bytes_.size())
            fail(path_, std::to_string(bytes_.size() - offset_) + " bytes after the last record at byte " +
                            std::to_string(offset_));
    }
    template <class T>
    void copy(T* out, std::size_t count)
    {
        std::memcpy(out, bytes_.data() + offset_, count * sizeof(T));
        offset_ += count * sizeof(T);
    }
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
    std::vector<char> bytes_;
    std::size_t offset_ = 0;
};

bool finite(glm::vec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Writes through a temporary file in the same folder, renamed over the target at the end.
template <class Body>
void write_atomically(const fs::path& path, Body body)
{
    const fs::path temporary = path.string() + ".tmp-" + std::to_string(getpid());
    {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        if (!out)
            fail(path, "cannot be opened for writing");
        body(out);
        out.flush();
        if (!out) {
            out.close();
            std::error_code ignored;
            fs::remove(temporary, ignored);
            fail(path, "write failed");
        }
    }
    std::error_code error;
    fs::rename(temporary, path, error);
    if (error) {
        fs::remove(temporary, error);
        fail(path, "cannot be renamed into place");
    }
}

void put_u32(std::ostream& out, std::uint32_t v) { out.write(reinterpret_cast<const char*>(&v), 4); }

std::uint32_t count32(const fs::path& path, std::size_t n, const char* what)
{
    if (n > 0xffffffffull)
        fail(path, std::string("too many ") + what + " for a u32 count");
    return std::uint32_t(n);
}

} // namespace

std::vector<glm::vec3> MeshFile::soup() const
{
    std::vector<glm::vec3> p;
    p.reserve(3 * triangles.size());
    for (const glm::uvec3& t : triangles)
        for (int k = 0; k < 3; ++k)
            p.push_back(vertices[t[k]]);
    return p;
}

MeshFile read_mesh_file(const fs::path& path)
{
    Reader r(path, read_all(path));
    r.magic("MSH1", "MSH1 mesh");
    const std::uint32_t vertex_count = r.u32("the vertex count");
    const std::uint32_t triangle_count = r.u32("the triangle count");
    r.expect_records(std::uint64_t(vertex_count) * 12 + std::uint64_t(triangle_count) * 12, 1,
                     "bytes of vertices and triangles");
    MeshFile mesh;
    mesh.vertices.resize(vertex_count);
    mesh.triangles.resize(triangle_count);
    r.copy(mesh.vertices.data(), vertex_count);
    r.copy(mesh.triangles.data(), triangle_count);
    r.expect_end();
    for (std::uint32_t i = 0; i < vertex_count; ++i)
        if (!finite(mesh.vertices[i]))
            fail(path, "vertex " + std::to_string(i) + " has a non-finite coordinate");
    for (std::uint32_t i = 0; i < triangle_count; ++i)
        for (int k = 0; k < 3; ++k)
            if (mesh.triangles[i][k] >= vertex_count)
                fail(path, "triangle " + std::to_string(i) + ": index " + std::to_string(mesh.triangles[i][k]) +
                               " out of range for " + std::to_string(vertex_count) + " vertices");
    return mesh;
}

std::vector<gpu::TraceRay> read_ray_file(const fs::path& path)
{
    Reader r(path, read_all(path));
    r.magic("RAY1", "RAY1 ray");
    const std::uint32_t count = r.u32("the ray count");
    r.expect_records(count, 32, "rays");
    // The file's record (origin, direction, tnear, tfar) is reordered into TraceRay's std430 layout.
    std::vector<float> values(std::size_t(count) * 8);
    r.copy(values.data(), values.size());
    r.expect_end();
    std::vector<gpu::TraceRay> rays(count);
    for (std::uint32_t i = 0; i < count; ++i) {
        const float* v = &values[std::size_t(i) * 8];
        gpu::TraceRay& ray = rays[i];
        ray.origin = glm::vec3(v[0], v[1], v[2]);
        ray.direction = glm::vec3(v[3], v[4], v[5]);
        ray.t_min = v[6];
        ray.t_max = v[7];
        const std::string where = "ray " + std::to_string(i) + ": ";
        if (!finite(ray.origin))
            fail(path, where + "non-finite origin");
        if (!finite(ray.direction) || ray.direction == glm::vec3(0.0f))
            fail(path, where + "zero or non-finite direction");
        if (!(ray.t_min >= 0.0f) || !std::isfinite(ray.t_min))
            fail(path, where + "tnear must be finite and >= 0");
        if (std::isnan(ray.t_max) || ray.t_max < ray.t_min)
            fail(path, where + "tfar must be a number >= tnear");
    }
    return rays;
}

void write_mesh_file(const fs::path& path, const MeshFile& mesh)
{
    write_atomically(path, [&](std::ostream& out) {
        out.write("MSH1", 4);
        put_u32(out, count32(path, mesh.vertices.size(), "vertices"));
        put_u32(out, count32(path, mesh.triangles.size(), "triangles"));
        out.write(reinterpret_cast<const char*>(mesh.vertices.data()), std::streamsize(mesh.vertices.size() * 12));
        out.write(reinterpret_cast<const char*>(mesh.triangles.data()), std::streamsize(mesh.triangles.size() * 12));
    });
}

void write_ray_file(const fs::path& path, std::span<const gpu::TraceRay> rays)
{
    write_atomically(path, [&](std::ostream& out) {
        out.write("RAY1", 4);
        put_u32(out, count32(path, rays.size(), "rays"));
        for (const gpu::TraceRay& r : rays) {
            const float v[8] = {r.origin.x, r.origin.y, r.origin.z, r.direction.x, r.direction.y, r.direction.z, r.t_min, r.t_max};
            out.write(reinterpret_cast<const char*>(v), sizeof(v));
        }
    });
}

void write_hit_file(const fs::path& path, std::span<const gpu::TraceHit> hits)
{
    write_atomically(path, [&](std::ostream& out) {
        out.write("HIT1", 4);
        put_u32(out, count32(path, hits.size(), "hits"));
        out.write(reinterpret_cast<const char*>(hits.data()), std::streamsize(hits.size_bytes()));
    });
}

std::vector<gpu::TraceHit> read_hit_file(const fs::path& path)
{
    Reader r(path, read_all(path));
    r.magic("HIT1", "HIT1 hit");
    const std::uint32_t count = r.u32("the hit count");
    r.expect_records(count, sizeof(gpu::TraceHit), "hits");
    std::vector<gpu::TraceHit> hits(count);
    r.copy(hits.data(), count);
    r.expect_end();
    return hits;
}

HitTotals hit_totals(std::span<const gpu::TraceHit> hits)
{
    HitTotals totals;
    for (const gpu::TraceHit& h : hits)
        if (h.primitive != gpu::RS_TRACE_MISS) {
            ++totals.hits;
            totals.distance_sum += h.t;
        }
    return totals;
}

} // namespace rs::bench
