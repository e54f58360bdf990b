#!/usr/bin/env python3
"""Writes scenes/cornell-box.gltf: a self-contained Cornell box for raystack (glTF 2.0, buffer embedded).

Usage: tools/make_cornell_box.py [OUTPUT]   (default: scenes/cornell-box.gltf beside this folder)

The box follows the classic Cornell box's measurements in metres and glTF's conventions (+Y up, front
faces counter-clockwise, camera looking down its local -Z): 0.556 wide (x in [-0.278, 0.278]), 0.548
high, 0.559 deep (z in [-0.559, 0]), open towards +Z where the camera stands. White floor, ceiling and
back wall, red wall on the camera's left (-X), green on its right (+X), a short and a tall block (one unit
cube mesh's accessors, placed with rotation and non-uniform scale under a common parent node), and a
0.13 x 0.105 emissive quad half a millimetre below the ceiling facing down. Because a ray caster needs
a punctual light, a KHR_lights_punctual point light hangs 1 cm below the emissive quad; its intensity is
the quad's on-axis radiant intensity, emitted radiance x area, so both light the box about equally.

Every surface is diffuse (metallic 0, roughness 1, KHR_materials_specular specularFactor 0) except the
tall block, a glossy white dielectric (roughness 0.35, the glTF default specular layer).
"""

import base64
import json
import math
import os
import struct
import sys

WIDTH, HEIGHT, DEPTH = 0.556, 0.548, 0.559
HALF_W, HALF_D = WIDTH / 2, DEPTH / 2
LIGHT_HALF = (0.065, 0.0525)  # x, z half extents of the ceiling light
LIGHT_Y = HEIGHT - 0.0005
LIGHT_Z = -HALF_D
EMISSION_COLOR = (1.0, 0.7607168, 0.3673014)
EMISSION_STRENGTH = 18.387


def normalize(v):
    n = math.sqrt(sum(c * c for c in v))
    return tuple(c / n for c in v)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def quad(center, normal, tangent, half_u, half_v):
    """A rectangle facing `normal`; the second edge is normal x tangent, so (tangent, normal x tangent, normal)
    is right-handed and the corners below run counter-clockwise seen from the front."""
    u = normalize(tangent)
    v = cross(normal, u)
    corners = []
    for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
        corners.append(tuple(center[i] + su * half_u * u[i] + sv * half_v * v[i] for i in range(3)))
    return corners, [tuple(normal)] * 4, [0, 1, 2, 0, 2, 3]


def unit_cube():
    positions, normals, indices = [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = [0.0, 0.0, 0.0]
            n[axis] = sign
            t = [0.0, 0.0, 0.0]
            t[(axis + 1) % 3] = 1.0
            p, nn, idx = quad(tuple(0.5 * c for c in n), tuple(n), tuple(t), 0.5, 0.5)
            base = len(positions)
            positions += p
            normals += nn
            indices += [base + i for i in idx]
    return positions, normals, indices


class Builder:
    def __init__(self):
        self.data = bytearray()
        self.gltf = {"bufferViews": [], "accessors": []}

    def _view(self, payload, target):
        while len(self.data) % 4:
            self.data.append(0)
        self.gltf["bufferViews"].append(
            {"buffer": 0, "byteOffset": len(self.data), "byteLength": len(payload), "target": target})
        self.data += payload
        return len(self.gltf["bufferViews"]) - 1

    def vec3(self, values):
        payload = b"".join(struct.pack("<3f", *v) for v in values)
        accessor = {"bufferView": self._view(payload, 34962), "componentType": 5126, "count": len(values), "type": "VEC3"}
        # 3.7.2.1: POSITION accessors must carry min and max; they are harmless on normals. The float32
        # round trip keeps them equal to the stored values.
        stored = [struct.unpack("<3f", struct.pack("<3f", *v)) for v in values]
        accessor["min"] = [min(v[i] for v in stored) for i in range(3)]
        accessor["max"] = [max(v[i] for v in stored) for i in range(3)]
        self.gltf["accessors"].append(accessor)
        return len(self.gltf["accessors"]) - 1

    def indices(self, values):
        payload = struct.pack("<%dH" % len(values), *values)
        self.gltf["accessors"].append({"bufferView": self._view(payload, 34963), "componentType": 5123,
                                       "count": len(values), "type": "SCALAR"})
        return len(self.gltf["accessors"]) - 1

    def geometry(self, positions, normals, indices):
        return {"POSITION": self.vec3(positions), "NORMAL": self.vec3(normals)}, self.indices(indices)


def diffuse(name, rgb):
    return {"name": name,
            "pbrMetallicRoughness": {"baseColorFactor": list(rgb) + [1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
            "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}


def y_rotation(degrees):
    half = math.radians(degrees) / 2
    return [0.0, math.sin(half), 0.0, math.cos(half)]


def build():
    b = Builder()
    materials = [
        diffuse("white", (0.73, 0.73, 0.73)),
        diffuse("red", (0.63, 0.065, 0.05)),
        diffuse("green", (0.14, 0.45, 0.091)),
        {"name": "light",
         "pbrMetallicRoughness": {"baseColorFactor": [0.0, 0.0, 0.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
         "emissiveFactor": list(EMISSION_COLOR),
         "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": EMISSION_STRENGTH},
                        "KHR_materials_specular": {"specularFactor": 0.0}}},
        {"name": "glossy_white",
         "pbrMetallicRoughness": {"baseColorFactor": [0.73, 0.73, 0.73, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.35}},
    ]
    WHITE, RED, GREEN, LIGHT, GLOSSY = range(5)

    half_h = HEIGHT / 2
    surfaces = [
        ("floor", quad((0.0, 0.0, -HALF_D), (0, 1, 0), (1, 0, 0), HALF_W, HALF_D), WHITE),
        ("ceiling", quad((0.0, HEIGHT, -HALF_D), (0, -1, 0), (1, 0, 0), HALF_W, HALF_D), WHITE),
        ("back_wall", quad((0.0, half_h, -DEPTH), (0, 0, 1), (1, 0, 0), HALF_W, half_h), WHITE),
        ("red_wall", quad((-HALF_W, half_h, -HALF_D), (1, 0, 0), (0, 0, 1), HALF_D, half_h), RED),
        ("green_wall", quad((HALF_W, half_h, -HALF_D), (-1, 0, 0), (0, 0, 1), HALF_D, half_h), GREEN),
        ("light", quad((0.0, LIGHT_Y, LIGHT_Z), (0, -1, 0), (1, 0, 0), LIGHT_HALF[0], LIGHT_HALF[1]), LIGHT),
    ]
    meshes, nodes = [], []
    for name, geometry, material in surfaces:
        attributes, indices = b.geometry(*geometry)
        meshes.append({"name": name, "primitives": [{"attributes": attributes, "indices": indices, "material": material, "mode": 4}]})
        nodes.append({"name": name, "mesh": len(meshes) - 1})

    # Two meshes share the cube's accessors and differ in material only.
    cube_attributes, cube_indices = b.geometry(*unit_cube())
    for name, material in (("short_block", WHITE), ("tall_block", GLOSSY)):
        meshes.append({"name": name, "primitives": [{"attributes": cube_attributes, "indices": cube_indices, "material": material, "mode": 4}]})
    blocks_z = -0.26
    nodes.append({"name": "short_block", "mesh": len(meshes) - 2, "translation": [0.0925, 0.0825, -0.169 - blocks_z],
                  "rotation": y_rotation(-17.0), "scale": [0.165, 0.165, 0.165]})
    nodes.append({"name": "tall_block", "mesh": len(meshes) - 1, "translation": [-0.0905, 0.165, -0.35125 - blocks_z],
                  "rotation": y_rotation(17.2), "scale": [0.165, 0.33, 0.165]})
    nodes.append({"name": "blocks", "translation": [0.0, 0.0, blocks_z], "children": [len(nodes) - 2, len(nodes) - 1]})

    light_area = 4 * LIGHT_HALF[0] * LIGHT_HALF[1]
    nodes.append({"name": "ceiling_point_light", "translation": [0.0, LIGHT_Y - 0.01, LIGHT_Z],
                  "extensions": {"KHR_lights_punctual": {"light": 0}}})
    # Classic Cornell camera: 0.8 m in front of the opening, 35 mm lens on a 25 mm film (39.3 degrees).
    nodes.append({"name": "camera", "camera": 0, "translation": [0.0, 0.273, 0.8]})

    gltf = {
        "asset": {"version": "2.0", "generator": "raystack tools/make_cornell_box.py"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_specular"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "ceiling_point_light", "type": "point", "color": list(EMISSION_COLOR),
             "intensity": EMISSION_STRENGTH * light_area}]}},
        "scene": 0,
        "scenes": [{"name": "cornell-box", "nodes": [i for i, n in enumerate(nodes) if n["name"] not in ("short_block", "tall_block")]}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "cameras": [{"name": "camera", "type": "perspective",
                     "perspective": {"yfov": 2 * math.atan(12.5 / 35.0), "aspectRatio": 1.0, "znear": 0.01}}],
    }
    gltf.update(b.gltf)
    gltf["buffers"] = [{"byteLength": len(b.data),
                        "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(b.data)).decode("ascii")}]
    return gltf


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.normpath(os.path.join(here, "..", "scenes", "cornell-box.gltf"))
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    with open(out, "w", encoding="utf-8") as f:
        json.dump(build(), f, indent=1)
        f.write("\n")
    print(out)


if __name__ == "__main__":
    main()
