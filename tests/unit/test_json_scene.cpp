// The native JSON scene format (host/scene/json_scene_loader.cpp, docs/scene-format.md): the documented
// complete example, what each key becomes, meshes loaded once, the material mapping of classic and glTF
// materials into the one GPU record, and an error naming the JSON path for each kind of bad input.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "packed/packed_scene.h"
#include "scene/json_scene_loader.h"
#include "scene/material.h"
#include "support/test_support.h"

namespace rs {
namespace {

Scene parse(const std::string& text, std::string* notes = nullptr)
{
    std::ostringstream out;
    Scene s = parse_json_scene(text, "t.json", test::source_dir() / "scenes", out);
    if (notes)
        *notes = out.str();
    return s;
}

// The first ```json block of docs/scene-format.md.
std::string documented_example()
{
    std::ifstream in(test::source_dir() / "docs" / "scene-format.md");
    std::stringstream s;
    s << in.rdbuf();
    std::string text = s.str();
    std::size_t begin = text.find("```json\n");
    std::size_t end = text.find("```", begin + 8);
    EXPECT_NE(begin, std::string::npos);
    return text.substr(begin + 8, end - begin - 8);
}

TEST(JsonScene, DocumentedExampleLoadsWithEveryKey)
{
    std::string notes;
    Scene s = parse(documented_example(), &notes);
    ASSERT_TRUE(s.camera);
    EXPECT_NEAR(glm::degrees(s.camera->yfov), 40.0f, 1e-4f);
    EXPECT_NEAR(glm::length(glm::vec3(s.camera->camera_to_world[3]) - glm::vec3(0, 1.5f, 6)), 0.0f, 1e-5f);
    // The camera looks down its -Z at look_at.
    glm::vec3 forward = -glm::vec3(s.camera->camera_to_world[2]);
    EXPECT_NEAR(glm::dot(forward, glm::normalize(glm::vec3(0, -0.5f, -6))), 1.0f, 1e-5f);
    EXPECT_EQ(s.render.integrator, "whitted");
    EXPECT_EQ(s.render.width, 640u);
    EXPECT_EQ(s.render.spp, 16u);
    EXPECT_EQ(s.render.max_depth, 5u);
    EXPECT_FLOAT_EQ(*s.render.min_contribution, 0.001f);
    EXPECT_EQ(s.render.shadow_rays, 4u);
    EXPECT_EQ(s.render.glossy_rays, 4u);
    EXPECT_EQ(s.render.low_discrepancy, false);
    EXPECT_EQ(s.environment.color, glm::vec3(0.25f, 0.35f, 0.6f));
    EXPECT_NE(s.environment.map_path.find("sky.hdr"), std::string::npos);

    // 6 listed materials, one glTF default material for the unmaterialled cube placed without override,
    // and one emitting material per area light (quad, disk, sphere).
    ASSERT_EQ(s.materials.size(), 6u + 1u + 3u);
    const Material& floor = s.materials[0];
    ASSERT_TRUE(floor.classic && floor.checker);
    EXPECT_EQ(floor.classic->kd, glm::vec3(0.9f, 0.1f, 0.1f));
    EXPECT_EQ(floor.checker->color, glm::vec3(0.9f, 0.9f, 0.1f));
    const Material& steel = s.materials[2];
    ASSERT_TRUE(steel.classic);
    EXPECT_TRUE(steel.classic->fresnel);
    EXPECT_FLOAT_EQ(*steel.classic->f0, 0.8f);
    EXPECT_FLOAT_EQ(s.materials[3].classic->glossy_exponent, 60.0f);
    const Material& glass = s.materials[4];
    EXPECT_EQ(glass.classic->k_trans, glm::vec3(0.95f, 0.97f, 1.0f));
    EXPECT_FLOAT_EQ(glass.ior, 1.5f);
    EXPECT_FLOAT_EQ(glass.transmission, 1.0f) << "the path tracer sees classic glass as glass";
    const Material& plastic = s.materials[5];
    EXPECT_FALSE(plastic.classic);
    EXPECT_FLOAT_EQ(plastic.roughness, 0.4f);
    EXPECT_EQ(plastic.base_color, glm::vec3(0.2f, 0.4f, 0.8f));

    // Objects: plane and two spheres are shapes; the cube file is read once, its mesh copied for the
    // override material, and placed twice; the quad light adds a mesh, the disk and sphere lights shapes.
    ASSERT_EQ(s.shapes.size(), 3u + 2u);
    EXPECT_EQ(s.shapes[0].kind, Shape::Kind::plane);
    EXPECT_NEAR(glm::length(s.shapes[0].u), 20.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(glm::normalize(glm::cross(s.shapes[0].u, s.shapes[0].v)), glm::vec3(0, 1, 0)), 1.0f, 1e-6f);
    EXPECT_EQ(s.shapes[2].material, 4u) << "material by index";
    EXPECT_EQ(s.meshes.size(), 1u + 1u + 1u) << "the cube, its copy with the override, the quad light";
    ASSERT_EQ(s.instances.size(), 3u);
    EXPECT_EQ(s.meshes[s.instances[0].mesh].triangle_materials[0], 5u);
    EXPECT_EQ(s.meshes[s.instances[1].mesh].triangle_materials[0], 6u);
    EXPECT_NEAR(s.instances[1].object_to_world[0][0], 0.3f, 1e-6f);
    // translate (2.5, 0.5, -1) · rotate 30 degrees about Y · scale 0.5: the cube's +X corner direction.
    glm::vec3 x_axis = glm::vec3(s.instances[0].object_to_world * glm::vec4(1, 0, 0, 0));
    EXPECT_NEAR(glm::length(x_axis - 0.5f * glm::vec3(std::cos(glm::radians(30.0f)), 0, -std::sin(glm::radians(30.0f)))),
                0.0f, 1e-5f);

    ASSERT_EQ(s.lights.size(), 6u);
    EXPECT_EQ(s.lights[0].kind, Light::Kind::point);
    EXPECT_FLOAT_EQ(s.lights[0].intensity, 40.0f);
    EXPECT_EQ(s.lights[1].kind, Light::Kind::spot);
    EXPECT_NEAR(s.lights[1].outer_cone, glm::radians(25.0f), 1e-6f);
    EXPECT_EQ(s.lights[2].kind, Light::Kind::directional);
    for (int i = 3; i < 6; ++i) {
        EXPECT_EQ(s.lights[i].kind, Light::Kind::area);
        EXPECT_GT(s.materials[s.lights[i].material].emission.x, 0.0f);
    }
    EXPECT_EQ(s.materials[s.lights[3].material].emission, glm::vec3(5.0f));

    // Everything packs, the environment map included, and each area light owns its emitters.
    PackedScene packed = pack_scene(s);
    EXPECT_FALSE(packed.environment_map.empty());
    for (int i = 3; i < 6; ++i) {
        const gpu::Light& l = packed.lights[i];
        EXPECT_EQ(l.kind.x, gpu::RS_LIGHT_AREA);
        EXPECT_EQ(l.kind.z, i == 3 ? 2u : 1u) << "a quad is two triangles, a disk or a sphere one primitive";
        for (std::uint32_t k = l.kind.y; k < l.kind.y + l.kind.z; ++k)
            EXPECT_EQ(packed.triangles[packed.emitters[k].primitive].material, s.lights[i].material);
        EXPECT_EQ(glm::vec3(l.intensity), glm::vec3(0.0f));
    }
}

TEST(JsonScene, MeshFileIsLoadedOnceAndPlacedTwice)
{
    std::string notes;
    Scene s = parse(R"({"objects": [
        {"type": "mesh", "file": "meshes/cube.gltf"},
        {"type": "mesh", "file": "meshes/../meshes/cube.gltf", "transform": {"translate": [3, 0, 0]}}]})",
                    &notes);
    EXPECT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.materials.size(), 1u) << "the file's default material, once";
    ASSERT_EQ(s.instances.size(), 2u);
    EXPECT_EQ(s.instances[0].mesh, s.instances[1].mesh);
    EXPECT_EQ(glm::vec3(s.instances[1].object_to_world[3]), glm::vec3(3, 0, 0));
    EXPECT_EQ(s.triangle_count(), 24u);
}

TEST(JsonScene, ClassicMaterialsGoToTheGpuRecordUnchanged)
{
    Scene s = parse(R"({"materials": [
        {"ka": [0.1, 0.2, 0.3], "kd": 0.5, "ks": 0.25, "q": 64, "k_refl": [0.7, 0.6, 0.5], "k_trans": 0.4, "ior": 1.33,
         "fresnel": true, "f0": 0.1, "glossy_exponent": 30, "checker": {"color": [0, 1, 0], "scale": 2}},
        {"kd": 0.8}, {"k_trans": 1, "fresnel": true, "thin_walled": true}]})");
    gpu::Material g = to_gpu_material(s.materials[0]);
    EXPECT_EQ(glm::vec3(g.ambient), glm::vec3(0.1f, 0.2f, 0.3f));
    EXPECT_EQ(glm::vec3(g.diffuse), glm::vec3(0.5f));
    EXPECT_FLOAT_EQ(g.diffuse.w, 64.0f);
    EXPECT_EQ(glm::vec3(g.specular), glm::vec3(0.25f));
    EXPECT_EQ(g.reflection, glm::vec4(0.7f, 0.6f, 0.5f, 30.0f));
    EXPECT_EQ(g.transmission, glm::vec4(0.4f, 0.4f, 0.4f, 1.33f));
    EXPECT_FLOAT_EQ(g.specular_color.w, 0.1f);
    EXPECT_NE(g.flags.x & gpu::RS_MATERIAL_FRESNEL, 0u);
    EXPECT_EQ(g.flags.x & gpu::RS_MATERIAL_THIN_WALLED, 0u) << "classic transmission is a solid";
    EXPECT_EQ(g.checker, glm::vec4(0, 1, 0, 2));
    gpu::Material d = to_gpu_material(s.materials[1]);
    EXPECT_EQ(glm::vec3(d.ambient), glm::vec3(ambient_fraction * 0.8f)) << "ka defaults to 5% of kd + ks";
    EXPECT_EQ(glm::vec3(d.reflection), glm::vec3(0.0f));
    EXPECT_EQ(d.flags.x & gpu::RS_MATERIAL_FRESNEL, 0u) << "constant coefficients unless fresnel is set";
    EXPECT_LT(d.specular_color.w, 0.0f) << "F0 from the ior";
    EXPECT_NE(to_gpu_material(s.materials[2]).flags.x & gpu::RS_MATERIAL_THIN_WALLED, 0u);
}

TEST(JsonScene, GltfMaterialsMapToReflectionAndTransmission)
{
    Material mirror; // glTF: smooth metal
    mirror.base_color = glm::vec3(0.9f, 0.8f, 0.7f);
    mirror.metallic = 1.0f;
    mirror.roughness = 0.0f;
    gpu::Material m = to_gpu_material(mirror);
    EXPECT_EQ(m.reflection, glm::vec4(0.9f, 0.8f, 0.7f, 0.0f)) << "a constant k_refl = base colour, a perfect mirror";
    EXPECT_EQ(m.flags.x & gpu::RS_MATERIAL_FRESNEL, 0u);

    Material rough = mirror;
    rough.roughness = 0.3f;
    EXPECT_FLOAT_EQ(to_gpu_material(rough).reflection.w, phong_exponent(0.3f)) << "glossy lobe from the roughness";
    rough.roughness = 1.0f;
    EXPECT_EQ(glm::vec3(to_gpu_material(rough).reflection), glm::vec3(0.0f)) << "too rough to reflect";

    Material glass;
    glass.base_color = glm::vec3(1.0f, 0.9f, 0.8f);
    glass.metallic = 0.0f;
    glass.roughness = 0.0f;
    glass.transmission = 1.0f;
    glass.ior = 1.5f;
    glass.volume = true;
    gpu::Material g = to_gpu_material(glass);
    EXPECT_NE(g.flags.x & gpu::RS_MATERIAL_FRESNEL, 0u) << "dielectrics mix by Schlick's F";
    EXPECT_EQ(glm::vec3(g.reflection), glm::vec3(1.0f));
    EXPECT_EQ(g.transmission, glm::vec4(1.0f, 0.9f, 0.8f, 1.5f));
    EXPECT_LT(g.specular_color.w, 0.0f) << "F0 from the ior";

    Material diffuse = glass; // the reference scenes' diffuse: no specular layer
    diffuse.transmission = 0.0f;
    diffuse.specular = 0.0f;
    diffuse.roughness = 1.0f;
    gpu::Material d = to_gpu_material(diffuse);
    EXPECT_EQ(glm::vec3(d.reflection), glm::vec3(0.0f));
    EXPECT_EQ(glm::vec3(d.transmission), glm::vec3(0.0f));
}

struct BadScene {
    const char* json;
    const char* message; // what the error line must contain after "t.json: "
};

void PrintTo(const BadScene& b, std::ostream* os) { *os << b.message; }

class JsonSceneErrors : public ::testing::TestWithParam<BadScene> {};

TEST_P(JsonSceneErrors, NameTheJsonPath)
{
    try {
        parse(GetParam().json);
        FAIL() << "no error for " << GetParam().json;
    } catch (const SceneError& e) {
        std::string what = e.what();
        EXPECT_EQ(what.find('\n'), std::string::npos) << what;
        EXPECT_EQ(what.rfind("t.json: ", 0), 0u) << what;
        EXPECT_NE(what.find(GetParam().message), std::string::npos) << what;
    }
}

INSTANTIATE_TEST_SUITE_P(
    All, JsonSceneErrors,
    ::testing::Values(
        BadScene{R"({"materials": [{"kd": 1}, {"kd": 1}, {"ior": -1}]})", "t.json: materials[2].ior: expected a number > 0"},
        BadScene{R"({"materials": [{"ior": "1.5"}]})", "materials[0].ior: expected a number > 0"},
        BadScene{R"({"materials": [{"kd": [1, 2]}]})", "materials[0].kd: expected a colour"},
        BadScene{R"({"materials": [{"kd": [1, -2, 0]}]})", "materials[0].kd[1]: expected a number >= 0"},
        BadScene{R"({"materials": [{"k_reflect": 1}]})", "materials[0].k_reflect: unknown key (expected one of: name, ka"},
        BadScene{R"({"materials": [{"f0": 1.5}]})", "materials[0].f0: expected a number in [0, 1]"},
        BadScene{R"({"materials": [{"fresnel": 1}]})", "materials[0].fresnel: expected true or false"},
        BadScene{R"({"materials": [{"checker": {"color": 1, "scale": 0}}]})", "materials[0].checker.scale: expected a number > 0"},
        BadScene{R"({"materials": [{"name": "a"}, {"name": "a"}]})", "materials[1].name: 'a' is already the name of materials[0]"},
        BadScene{R"({"materials": {"kd": 1}})", "materials: expected an array"},
        BadScene{R"({"camra": {}})", "camra: unknown key (expected one of: camera, render"},
        BadScene{R"([1, 2])", "t.json: expected a JSON object at the top level"},
        BadScene{"{\"camera\": {\"position\": [0, 0, 0],\n \"look_at\": }}", "t.json: line 2, column 13: syntax error"},
        BadScene{R"({"camera": {"position": [0, 0, 0], "look_at": [0, 0, 0]}})", "camera.look_at: equals camera.position"},
        BadScene{R"({"camera": {"position": [0, 0, 0], "look_at": [0, 1, 0]}})", "camera.look_at: the up vector is parallel to the viewing direction"},
        BadScene{R"({"camera": {"position": [0, 0, 0], "look_at": [0, 0, 1], "fov": 180}})", "camera.fov: expected a number in (0, 180)"},
        BadScene{R"({"camera": {"look_at": [0, 0, 1]}})", "camera: missing key 'position'"},
        BadScene{R"({"render": {"spp": 0}})", "render.spp: expected an integer in [1, 1048576]"},
        BadScene{R"({"render": {"max_depth": 2.5}})", "render.max_depth: expected an integer in [0, 64]"},
        BadScene{R"({"render": {"min_contribution": -1}})", "render.min_contribution: expected a number in [0, 1]"},
        BadScene{R"({"render": {"sampler": "halton"}})", "render.sampler: expected \"sobol\" or \"independent\", not \"halton\""},
        BadScene{R"({"environment": {"map": "nope.hdr"}})", "environment.map: no such file"},
        BadScene{R"({"objects": [{"type": "cone"}]})", "objects[0].type: unknown object type 'cone'"},
        BadScene{R"({"objects": [{"center": [0, 0, 0]}]})", "objects[0]: missing key 'type'"},
        BadScene{R"({"objects": [{"type": "sphere", "center": [0, 0, 0], "material": 0}]})", "objects[0]: missing key 'radius'"},
        BadScene{R"({"materials": [{"kd": 1}], "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 0, "material": 0}]})",
                 "objects[0].radius: expected a number > 0"},
        BadScene{R"({"materials": [{"name": "glass", "kd": 1}], "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "glas"}]})",
                 "objects[0].material: no material named 'glas'"},
        BadScene{R"({"materials": [{"kd": 1}], "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": 3}]})",
                 "objects[0].material: materials has no entry 3 (it has 1)"},
        BadScene{R"({"materials": [{"kd": 1}], "objects": [{"type": "plane", "normal": [0, 0, 0], "material": 0}]})",
                 "objects[0].normal: expected a non-zero vector of 3 numbers"},
        BadScene{R"({"materials": [{"kd": 1}], "objects": [{"type": "plane", "normal": [0, 1, 0], "size": [1, 2, 3], "material": 0}]})",
                 "objects[0].size: expected a number > 0 or an array of 2 numbers > 0"},
        BadScene{R"({"objects": [{"type": "mesh", "file": "meshes/nope.gltf"}]})", "objects[0].file: no such file"},
        BadScene{R"({"objects": [{"type": "mesh", "file": "meshes/cube.gltf", "transform": [1, 0, 0]}]})",
                 "objects[0].transform: expected an object {translate, rotate, scale} or an array of 16 numbers"},
        BadScene{R"({"objects": [{"type": "mesh", "file": "meshes/cube.gltf", "transform": {"rotate": [0, 90]}}]})",
                 "objects[0].transform.rotate: expected an array of 3 numbers"},
        BadScene{R"({"objects": [{"type": "mesh", "file": "meshes/cube.gltf", "transform": {"scale": 0}}]})",
                 "objects[0].transform.scale: expected non-zero scale factors"},
        BadScene{R"({"objects": [{"type": "mesh", "file": "../docs/scene-format.md"}]})", "objects[0].file: "},
        BadScene{R"({"lights": [{"type": "area"}]})", "lights[0].type: unknown light type 'area'"},
        BadScene{R"({"lights": [{"type": "point", "position": [0, 0, 0], "intensity": -1}]})",
                 "lights[0].intensity: expected a number >= 0"},
        BadScene{R"({"lights": [{"type": "quad", "corner": [0, 0, 0], "edge_u": [1, 0, 0], "edge_v": [2, 0, 0], "radiance": 1}]})",
                 "lights[0].edge_v: parallel to edge_u"},
        BadScene{R"({"lights": [{"type": "disk", "center": [0, 0, 0], "normal": [0, -1, 0], "radius": 1}]})",
                 "lights[0]: missing key 'radiance'"},
        BadScene{R"({"lights": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "radiance": 1, "double_sided": true}]})",
                 "lights[0].double_sided: unknown key"},
        BadScene{R"({"lights": [{"type": "spot", "position": [0, 0, 0], "direction": [0, -1, 0], "inner_cone": 30, "outer_cone": 20}]})",
                 "lights[0].inner_cone: expected an angle below outer_cone"}));

} // namespace
} // namespace rs
