// Analytic spheres, rectangles and disks (shaders/shared/intersect_shapes.h): exact distances from their
// implicit equations, precision far from the origin, normals, bounds, and their place in the BVH beside
// triangles (CPU traversal against a brute-force loop); the emitter table over them.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "bvh/bvh_traversal.h"
#include "packed/packed_scene.h"
#include "packed/primitives.h"
#include "shared/intersect_shapes.h"
#include "support/test_scenes.h"

namespace rs {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

gpu::Triangle sphere(glm::vec3 c, float r)
{
    Shape s;
    s.kind = Shape::Kind::sphere;
    s.center = c;
    s.radius = r;
    return to_gpu_primitive(s);
}

gpu::Triangle flat(Shape::Kind kind, glm::vec3 c, glm::vec3 u, glm::vec3 v)
{
    Shape s;
    s.kind = kind;
    s.center = c;
    s.u = u;
    s.v = v;
    return to_gpu_primitive(s);
}

bool hit(const gpu::Triangle& p, glm::vec3 o, glm::vec3 d, float& t, glm::vec3& local, float t_min = 0.0f, float t_max = kInf)
{
    return gpu::intersect_primitive(gpu::watertight_ray(o, d), o, d, p, t_min, t_max, t, local);
}

TEST(AnalyticShapes, SphereDistancesFromOutsideAndInside)
{
    gpu::Triangle s = sphere({0, 0, 0}, 1.0f);
    float t;
    glm::vec3 local;
    ASSERT_TRUE(hit(s, {0, 0, 5}, {0, 0, -1}, t, local));
    EXPECT_FLOAT_EQ(t, 4.0f);
    glm::vec3 p, n;
    gpu::surface_point(s, local, p, n);
    EXPECT_NEAR(glm::length(p - glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(n - glm::vec3(0, 0, 1)), 0.0f, 1e-6f) << "the outward normal";
    // From inside only the far root is ahead.
    ASSERT_TRUE(hit(s, {0, 0, 0.5f}, {0, 0, -1}, t, local));
    EXPECT_FLOAT_EQ(t, 1.5f);
    // t_max in front of the sphere, a miss beside it, a ray pointing away.
    EXPECT_FALSE(hit(s, {0, 0, 5}, {0, 0, -1}, t, local, 0.0f, 3.9f));
    EXPECT_FALSE(hit(s, {0, 1.001f, 5}, {0, 0, -1}, t, local));
    EXPECT_FALSE(hit(s, {0, 0, 5}, {0, 0, 1}, t, local));
    // Not unit directions: t is in units of the direction's length.
    ASSERT_TRUE(hit(s, {0, 0, 5}, {0, 0, -2}, t, local));
    EXPECT_FLOAT_EQ(t, 2.0f);
    // An oblique chord: the line x = 0.6 meets the unit sphere where z = +-0.8.
    ASSERT_TRUE(hit(s, {0.6f, 0, 3}, {0, 0, -1}, t, local));
    EXPECT_NEAR(t, 2.2f, 1e-6f);
}

TEST(AnalyticShapes, SmallSphereFarFromTheOriginIsHitAccurately)
{
    // A 1 cm sphere 10^4 m from the origin, seen from 1 km, where b^2 - 4ac would cancel most of its digits:
    // the form of Haines et al. keeps the hit within a fraction of a millimetre of the surface.
    const glm::dvec3 c(1e4, 1e4, 1e4);
    const double r = 0.01;
    gpu::Triangle s = sphere(glm::vec3(c), float(r));
    std::mt19937 gen(3);
    std::uniform_real_distribution<float> off(-0.007f, 0.007f);
    for (int i = 0; i < 200; ++i) {
        glm::vec3 o = glm::vec3(c) + glm::vec3(off(gen), off(gen), 1000.0f);
        glm::vec3 d(0, 0, -1);
        float t;
        glm::vec3 local;
        ASSERT_TRUE(hit(s, o, d, t, local)) << i;
        glm::dvec3 p = glm::dvec3(o) + double(t) * glm::dvec3(d);
        EXPECT_NEAR(glm::length(p - c), r, 2e-4) << "hit point off the surface, ray " << i;
        glm::vec3 q, n;
        gpu::surface_point(s, local, q, n);
        EXPECT_NEAR(glm::length(glm::dvec3(q) - c), r, 2e-3); // reprojected: within float spacing at 10^4
    }
}

TEST(AnalyticShapes, RectangleAndDiskBoundsAndFront)
{
    // The square [-2, 2] x [-1, 1] in the plane y = 3, facing +y (u x v = (2,0,0) x (0,0,-1) = (0,2,0)).
    const glm::vec3 c(0, 3, 0), u(2, 0, 0), v(0, 0, -1);
    gpu::Triangle rect = flat(Shape::Kind::plane, c, u, v);
    gpu::Triangle disk = flat(Shape::Kind::disk, c, u, v);
    float t;
    glm::vec3 local;
    ASSERT_TRUE(hit(rect, {1.5f, 10, 0.5f}, {0, -1, 0}, t, local));
    EXPECT_FLOAT_EQ(t, 7.0f);
    EXPECT_NEAR(local.x, 0.75f, 1e-6f);
    EXPECT_NEAR(local.y, -0.5f, 1e-6f);
    glm::vec3 p, n;
    gpu::surface_point(rect, local, p, n);
    EXPECT_NEAR(glm::length(p - glm::vec3(1.5f, 3, 0.5f)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(n - glm::vec3(0, 1, 0)), 0.0f, 1e-6f);
    // (1.5, 0.9) lies in the rectangle but outside the ellipse (0.75^2 + 0.9^2 > 1).
    EXPECT_TRUE(hit(rect, {1.5f, 10, 0.9f}, {0, -1, 0}, t, local));
    EXPECT_FALSE(hit(disk, {1.5f, 10, 0.9f}, {0, -1, 0}, t, local));
    EXPECT_TRUE(hit(disk, {1.0f, 10, 0.5f}, {0, -1, 0}, t, local));
    EXPECT_FALSE(hit(rect, {2.1f, 10, 0}, {0, -1, 0}, t, local));
    // From below (the back) it is hit too; a ray in the plane is not.
    EXPECT_TRUE(hit(rect, {0, -1, 0}, {0, 1, 0}, t, local));
    EXPECT_FALSE(hit(rect, {-5, 3, 0}, {1, 0, 0}, t, local));
    // An oblique parallelogram: (a, b) are coordinates in the basis u, v.
    gpu::Triangle slanted = flat(Shape::Kind::plane, {0, 0, 0}, {1, 0, 0}, {1, 0, -1});
    ASSERT_TRUE(hit(slanted, {1.5f, 1, -0.5f}, {0, -1, 0}, t, local));
    EXPECT_NEAR(local.x, 1.0f, 1e-6f); // (1.5, 0, -0.5) = 1.0 u + 0.5 v
    EXPECT_NEAR(local.y, 0.5f, 1e-6f);
}

TEST(AnalyticShapes, BoundsEncloseTheSurfaces)
{
    std::mt19937 gen(4);
    std::uniform_real_distribution<float> x(-1e4f, 1e4f), s(0.01f, 5.0f);
    for (int i = 0; i < 300; ++i) {
        Shape shape;
        shape.kind = Shape::Kind(i % 3);
        shape.center = {x(gen), x(gen), x(gen)};
        shape.radius = s(gen);
        shape.u = {s(gen), -s(gen), s(gen)};
        shape.v = glm::cross(shape.u, glm::vec3(0.3f, 1.0f, -0.2f)) * 0.3f;
        Bounds b = shape_bounds(shape);
        for (int k = 0; k < 64; ++k) {
            double a = 6.283185307179586 * double(k) / 64.0;
            glm::dvec3 p;
            if (shape.kind == Shape::Kind::sphere)
                p = glm::dvec3(shape.center) + double(shape.radius) * glm::dvec3(std::cos(a), std::sin(a), (k % 2) ? 0.3 : -0.2) /
                                                    glm::length(glm::dvec3(std::cos(a), std::sin(a), (k % 2) ? 0.3 : -0.2));
            else if (shape.kind == Shape::Kind::disk)
                p = glm::dvec3(shape.center) + std::cos(a) * glm::dvec3(shape.u) + std::sin(a) * glm::dvec3(shape.v);
            else
                p = glm::dvec3(shape.center) + ((k & 1) ? 1.0 : -1.0) * glm::dvec3(shape.u) +
                    ((k & 2) ? 1.0 : -1.0) * glm::dvec3(shape.v);
            for (int c = 0; c < 3; ++c) {
                EXPECT_LE(double(b.min[c]), p[c]);
                EXPECT_GE(double(b.max[c]), p[c]);
            }
        }
    }
}

// Triangles and analytic shapes in one BVH: the closest hit of the traversal equals a loop over every
// primitive with the same tests.
TEST(AnalyticShapes, MixedBvhTraversalMatchesBruteForce)
{
    Scene scene;
    scene.materials.resize(1);
    std::mt19937 gen(5);
    std::uniform_real_distribution<float> pos(-5.0f, 5.0f), size(0.05f, 1.0f);
    for (int i = 0; i < 40; ++i)
        test::add_mesh(scene, test::box_mesh(glm::vec3(pos(gen), pos(gen), pos(gen)), glm::vec3(pos(gen), pos(gen), pos(gen)) * 0.1f + glm::vec3(6.0f), 0));
    for (int i = 0; i < 120; ++i) {
        Shape s;
        s.kind = Shape::Kind(i % 3);
        s.center = {pos(gen), pos(gen), pos(gen)};
        s.radius = size(gen);
        s.u = glm::vec3(size(gen), 0.0f, size(gen) - 0.5f);
        s.v = glm::vec3(0.0f, size(gen), 0.2f);
        scene.shapes.push_back(s);
    }
    PackedScene packed = pack_scene(scene);
    ASSERT_EQ(packed.triangles.size(), scene.triangle_count() + scene.shapes.size());
    int hits = 0;
    for (int i = 0; i < 3000; ++i) {
        glm::vec3 o(pos(gen) * 2.0f, pos(gen) * 2.0f, pos(gen) * 2.0f);
        glm::vec3 d = glm::normalize(glm::vec3(pos(gen), pos(gen), pos(gen)));
        std::optional<Hit> h = trace_closest(packed.bvh, packed.triangles, Ray{o, d});
        float best = kInf;
        std::uint32_t best_index = 0;
        for (std::uint32_t k = 0; k < packed.triangles.size(); ++k) {
            float t;
            glm::vec3 local;
            if (hit(packed.triangles[k], o, d, t, local, 0.0f, best)) {
                best = t;
                best_index = k;
            }
        }
        ASSERT_EQ(h.has_value(), best < kInf) << "ray " << i;
        if (h) {
            ++hits;
            EXPECT_EQ(h->t, best) << "ray " << i;
            EXPECT_EQ(h->triangle, best_index) << "ray " << i;
            EXPECT_EQ(trace_any(packed.bvh, packed.triangles, Ray{o, d}), true);
        }
    }
    EXPECT_GT(hits, 500);
}

TEST(AnalyticShapes, EmitterTableCoversShapesGroupedByMaterial)
{
    Scene scene;
    Material dark, bright, dim;
    bright.emission = glm::vec3(2.0f);
    dim.emission = glm::vec3(0.5f);
    scene.materials = {dark, bright, dim};
    // Triangles of both emitting materials, interleaved, and shapes of both.
    test::add_mesh(scene, test::quad_mesh({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 2));
    test::add_mesh(scene, test::quad_mesh({0, 0, 2}, {1, 0, 0}, {0, 1, 0}, 1));
    test::add_mesh(scene, test::quad_mesh({0, 0, 4}, {1, 0, 0}, {0, 1, 0}, 0));
    Shape s;
    s.kind = Shape::Kind::sphere;
    s.center = {5, 0, 0};
    s.radius = 0.5f;
    s.material = 2;
    scene.shapes.push_back(s);
    s.kind = Shape::Kind::disk;
    s.center = {-5, 0, 0};
    s.u = {0.5f, 0, 0};
    s.v = {0, 0, -0.5f};
    s.material = 1;
    scene.shapes.push_back(s);
    s.kind = Shape::Kind::plane;
    s.center = {-5, 5, 0};
    s.u = {0.5f, 0, 0};
    s.v = {0, 0, -1.0f};
    s.material = 2;
    scene.shapes.push_back(s);
    PackedScene packed = pack_scene(scene);
    ASSERT_EQ(packed.emitters.size(), 2u + 2u + 3u);
    double total_area = 0.0, pmf = 0.0;
    std::uint32_t previous = 0;
    for (const gpu::Emitter& e : packed.emitters) {
        std::uint32_t m = packed.triangles[e.primitive].material;
        EXPECT_GE(m, previous) << "grouped by material";
        previous = m;
        EXPECT_FLOAT_EQ(e.area, primitive_area(packed.triangles[e.primitive]));
        total_area += e.area;
        pmf += e.pmf;
    }
    const double pi = 3.14159265358979;
    EXPECT_NEAR(total_area, 4 * 0.5 + 4 * pi * 0.25 + pi * 0.25 + 4 * 0.5, 1e-5); // 4 triangles, sphere, disk, rectangle
    EXPECT_NEAR(pmf, 1.0, 1e-6);
    EXPECT_FLOAT_EQ(packed.emitters.back().cdf, 1.0f);
}

} // namespace
} // namespace rs
