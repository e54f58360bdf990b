#include "bench/bench_scenes.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "bench/random_stream.h"
#include "scene/scene_defaults.h"
#include "scene/scene_loader.h"

namespace rs::bench {
namespace {

constexpr float kPi = 3.14159265358979f;

void add_triangle(std::vector<glm::vec3>& p, glm::vec3 a, glm::vec3 b, glm::vec3 c)
{
    p.push_back(a);
    p.push_back(b);
    p.push_back(c);
}

// A UV sphere of unit radius displaced along its normal by a sum of random plane waves over the direction
// (a smooth, band-limited bump field, up to 15% of the radius). Poles are closed by triangle fans, so no
// triangle is degenerate: 2 x slices x (stacks - 1) triangles.
void displaced_sphere(std::vector<glm::vec3>& p, std::size_t triangles, RandomStream& random)
{
    const int stacks = std::max(3, int(std::lround(std::sqrt(double(triangles) / 4.0))));
    const int slices = std::max(3, int(std::lround(double(triangles) / (2.0 * (stacks - 1)))));
    struct Wave {
        glm::vec3 k;
        float phase, amplitude;
    };
    std::vector<Wave> waves;
    for (int i = 0; i < 12; ++i) {
        glm::vec3 k(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
        const float frequency = 2.0f + 10.0f * random.next_float();
        waves.push_back({glm::normalize(k) * frequency, random.uniform(0, 2 * kPi), 0.0125f / (1.0f + 0.1f * frequency)});
    }
    auto vertex = [&](int stack, int slice) {
        const float theta = kPi * float(stack) / float(stacks);
        const float phi = 2.0f * kPi * float(slice % slices) / float(slices);
        const glm::vec3 d(std::sin(theta) * std::cos(phi), std::cos(theta), std::sin(theta) * std::sin(phi));
        float r = 1.0f;
        for (const Wave& w : waves)
            r += w.amplitude * std::sin(glm::dot(w.k, d) + w.phase);
        return r * d;
    };
    for (int j = 0; j < slices; ++j) { // counter-clockwise seen from outside
        add_triangle(p, vertex(0, 0), vertex(1, j + 1), vertex(1, j));
        add_triangle(p, vertex(stacks, 0), vertex(stacks - 1, j), vertex(stacks - 1, j + 1));
    }
    for (int i = 1; i + 1 < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            add_triangle(p, vertex(i, j), vertex(i, j + 1), vertex(i + 1, j + 1));
            add_triangle(p, vertex(i, j), vertex(i + 1, j + 1), vertex(i + 1, j));
        }
}

// Triangles with centres uniform in [-1, 1]^3 and vertices within one mean spacing (2 / n^(1/3)) of their
// centre: a ray across the cube meets about n^(1/3) / 8 of them, so boxes overlap heavily at every level.
void random_triangles(std::vector<glm::vec3>& p, std::size_t triangles, RandomStream& random)
{
    const float size = 2.0f / std::cbrt(float(std::max<std::size_t>(triangles, 1)));
    for (std::size_t i = 0; i < triangles; ++i) {
        const glm::vec3 c(random.uniform(-1, 1), random.uniform(-1, 1), random.uniform(-1, 1));
        glm::vec3 v[3];
        for (glm::vec3& x : v)
            x = c + size * glm::vec3(random.uniform(-0.5f, 0.5f), random.uniform(-0.5f, 0.5f), random.uniform(-0.5f, 0.5f));
        add_triangle(p, v[0], v[1], v[2]);
    }
}

// A square grid of lots on the ground plane y = 0 (two triangles), each with one box of random footprint
// and a heavy-tailed random height (a few towers among low blocks). A box has no bottom face (it would
// coincide with the ground), so 10 triangles per box.
void box_city(std::vector<glm::vec3>& p, std::size_t triangles, RandomStream& random)
{
    const std::size_t boxes = std::max<std::size_t>(1, (triangles - std::min<std::size_t>(triangles, 2)) / 10);
    const int grid = std::max(1, int(std::ceil(std::sqrt(double(boxes)))));
    const float half = 1.0f; // the city spans [-1, 1] in x and z
    const float lot = 2.0f * half / float(grid);
    add_triangle(p, {-half, 0, -half}, {-half, 0, half}, {half, 0, half});
    add_triangle(p, {-half, 0, -half}, {half, 0, half}, {half, 0, -half});
    for (std::size_t b = 0; b < boxes; ++b) {
        const int gx = int(b % std::size_t(grid));
        const int gz = int(b / std::size_t(grid));
        const float x0 = -half + lot * (gx + 0.1f + 0.3f * random.next_float());
        const float x1 = -half + lot * (gx + 0.6f + 0.3f * random.next_float());
        const float z0 = -half + lot * (gz + 0.1f + 0.3f * random.next_float());
        const float z1 = -half + lot * (gz + 0.6f + 0.3f * random.next_float());
        const float u = std::max(random.next_float(), 1e-3f);
        const float h = std::min(0.5f, lot * (0.5f + 0.5f / (u * u)) * 0.5f);
        const glm::vec3 c[8] = {{x0, 0, z0}, {x1, 0, z0}, {x1, 0, z1}, {x0, 0, z1},
                                {x0, h, z0}, {x1, h, z0}, {x1, h, z1}, {x0, h, z1}};
        const int faces[5][4] = {{4, 7, 6, 5}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
        for (const auto& f : faces) {
            add_triangle(p, c[f[0]], c[f[1]], c[f[2]]);
            add_triangle(p, c[f[0]], c[f[2]], c[f[3]]);
        }
    }
}

} // namespace

Bounds BenchScene::bounds() const
{
    Bounds b;
    for (const glm::vec3& v : positions)
        b.extend(v);
    return b;
}

const char* generator_name(Generator generator)
{
    switch (generator) {
    case Generator::displaced_sphere: return "sphere";
    case Generator::random_triangles: return "triangles";
    case Generator::box_city: return "city";
    }
    return "?";
}

std::string short_count(std::size_t n)
{
    std::ostringstream s;
    if (n >= 1000000)
        s << (n % 1000000 ? std::round(double(n) / 1e5) / 10.0 : double(n / 1000000)) << "M";
    else if (n >= 1000)
        s << (n % 1000 ? std::round(double(n) / 1e2) / 10.0 : double(n / 1000)) << "k";
    else
        s << n;
    return s.str();
}

BenchScene generate_scene(Generator generator, std::size_t triangles, std::uint64_t seed)
{
    BenchScene scene;
    scene.name = std::string(generator_name(generator)) + "-" + short_count(triangles);
    RandomStream random(seed * 0x2545f4914f6cdd1dull + std::uint64_t(generator) + 1);
    scene.positions.reserve(3 * triangles + 64);
    switch (generator) {
    case Generator::displaced_sphere:
        displaced_sphere(scene.positions, triangles, random);
        scene.origin = "generated: displaced UV sphere";
        break;
    case Generator::random_triangles:
        random_triangles(scene.positions, triangles, random);
        scene.origin = "generated: random small triangles in a cube";
        break;
    case Generator::box_city:
        box_city(scene.positions, triangles, random);
        scene.origin = "generated: city of boxes on a ground plane";
        break;
    }
    scene.origin += ", seed " + std::to_string(seed);
    const Bounds b = scene.bounds();
    scene.camera = default_camera(b);
    // Above the scene and off its axis, so that shadow rays cross it obliquely.
    scene.light = b.center() + glm::vec3(0.3f, 1.0f, 0.4f) * b.extent();
    return scene;
}

BenchScene load_bench_scene(const std::filesystem::path& path, const std::string& name)
{
    std::ostringstream notes; // complete_scene's notes are not news in a benchmark
    Scene scene = load_scene(path, notes);
    complete_scene(scene, notes);
    BenchScene bench;
    bench.name = name;
    bench.origin = path.string();
    bench.positions = flatten(scene).positions;
    bench.camera = *scene.camera;
    const Bounds b = bench.bounds();
    const Light& light = scene.lights.front();
    if (light.kind == Light::Kind::directional) // a point far up the light's direction stands in for it
        bench.light = b.center() - glm::normalize(light.direction) * 4.0f * glm::length(b.extent());
    else
        bench.light = light.position;
    return bench;
}

std::vector<std::filesystem::path> gltf_files_by_size(const std::filesystem::path& root)
{
    namespace fs = std::filesystem;
    std::vector<std::pair<std::uintmax_t, fs::path>> found;
    std::error_code error;
    if (!fs::is_directory(root, error))
        return {};
    for (auto it = fs::recursive_directory_iterator(root, error); !error && it != fs::recursive_directory_iterator();
         it.increment(error)) {
        if (!it->is_regular_file(error))
            continue;
        const fs::path& p = it->path();
        const std::string ext = p.extension().string();
        if (ext != ".gltf" && ext != ".glb")
            continue;
        std::uintmax_t bytes = it->file_size(error);
        if (ext == ".gltf")
            for (const auto& sibling : fs::directory_iterator(p.parent_path(), error))
                if (sibling.path().extension() == ".bin")
                    bytes += sibling.file_size(error);
        found.push_back({bytes, p});
    }
    std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : a.second < b.second;
    });
    std::vector<fs::path> paths;
    for (auto& f : found)
        paths.push_back(f.second);
    return paths;
}

} // namespace rs::bench
