#!/usr/bin/env python3
"""Mitsuba 3 as the path tracer's peer for `raystack bench` (docs/benchmarks.md).

Renders a glTF scene of the shared reference set (../shared/scenes, README there) with Mitsuba 3's
`path` integrator in the `llvm_ad_rgb` variant at several sample counts, and reports per sample count the
render time, pixel samples per second and the error against the reference image with the metrics the
shared README defines (relMSE, RMSE, MAE, luminance ratio), as one JSON document.

Mitsuba 3 has no glTF loader, so the scene is converted here: every mesh instance is flattened to world
space (node TRS or matrix, parent x local; normals by the inverse transpose, winding reversed under a
mirroring transform) and written as a binary PLY file, the camera becomes a `perspective` sensor looking
down the node's -Z with the file's vertical field of view, and each glTF material one of the five kinds the
shared README fixes (diffuse, mirror, glass, rough metal, emitter); any other material is an error.

Run it in the venv that tools/mitsuba_peer.sh makes (`pip install mitsuba numpy`). Mitsuba's LLVM backend
loads libLLVM at run time; when DRJIT_LIBLLVM_PATH is unset, the newest libLLVM-*.so* in the usual Debian
places is used.

    python tools/mitsuba_peer.py --scene ../shared/scenes/cornell/cornell.gltf \
        --reference ../shared/scenes/cornell/reference.exr --size 256 --spp 4,16,64 --json out.json
"""

import argparse
import base64
import glob
import json
import math
import os
import platform
import struct
import sys
import tempfile
import time


def fail(message):
    print("mitsuba_peer: error: " + message, file=sys.stderr)
    sys.exit(1)


def find_libllvm():
    if os.environ.get("DRJIT_LIBLLVM_PATH"):
        return
    candidates = []
    for pattern in ("/usr/lib/*-linux-gnu/libLLVM-*.so*", "/usr/lib/llvm-*/lib/libLLVM*.so*", "/usr/lib64/libLLVM*.so*"):
        candidates += glob.glob(pattern)

    def version(path):
        digits = "".join(c if c.isdigit() else " " for c in os.path.basename(path)).split()
        return tuple(int(d) for d in digits) if digits else (0,)

    if candidates:
        os.environ["DRJIT_LIBLLVM_PATH"] = max(candidates, key=version)


# ---------------------------------------------------------------------------------------------------------
# glTF 2.0 (the subset the shared scenes use: triangle lists, float POSITION / NORMAL, u8/u16/u32 indices)

COMPONENTS = {5121: ("B", 1), 5123: ("H", 2), 5125: ("I", 4), 5126: ("f", 4)}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def load_buffers(gltf, folder):
    buffers = []
    for b in gltf.get("buffers", []):
        uri = b.get("uri", "")
        if uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            with open(os.path.join(folder, uri), "rb") as f:
                buffers.append(f.read())
    return buffers


def read_accessor(np, gltf, buffers, index):
    a = gltf["accessors"][index]
    if "sparse" in a or "bufferView" not in a:
        fail("accessor %d: sparse or view-less accessors are not supported here" % index)
    view = gltf["bufferViews"][a["bufferView"]]
    code, size = COMPONENTS[a["componentType"]]
    width = WIDTH[a["type"]]
    stride = view.get("byteStride", size * width)
    start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
    data = buffers[view["buffer"]]
    dtype = np.dtype("<" + code)
    if stride == size * width:
        values = np.frombuffer(data, dtype=dtype, count=a["count"] * width, offset=start)
    else:
        values = np.concatenate([np.frombuffer(data, dtype=dtype, count=width, offset=start + i * stride)
                                 for i in range(a["count"])])
    return values.reshape(a["count"], width) if width > 1 else values


def node_matrix(np, node):
    if "matrix" in node:
        return np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T  # column-major in the file
    t = np.array(node.get("translation", [0, 0, 0]), dtype=np.float64)
    x, y, z, w = node.get("rotation", [0, 0, 0, 1])
    s = np.array(node.get("scale", [1, 1, 1]), dtype=np.float64)
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3] = r * s[None, :]
    m[:3, 3] = t
    return m


def material_kind(material, name):
    """(bsdf dict, emitted radiance or None) for one of the shared README's five material kinds."""
    pbr = material.get("pbrMetallicRoughness", {})
    ext = material.get("extensions", {})
    base = pbr.get("baseColorFactor", [1, 1, 1, 1])[:3]
    metallic = pbr.get("metallicFactor", 1.0)
    roughness = pbr.get("roughnessFactor", 1.0)
    emission = [c * ext.get("KHR_materials_emissive_strength", {}).get("emissiveStrength", 1.0)
                for c in material.get("emissiveFactor", [0, 0, 0])]
    transmission = ext.get("KHR_materials_transmission", {}).get("transmissionFactor", 0.0)
    specular = ext.get("KHR_materials_specular", {}).get("specularFactor", 1.0)
    rgb = lambda c: {"type": "rgb", "value": [float(v) for v in c]}
    if max(emission) > 0:
        return {"type": "diffuse", "reflectance": rgb(base)}, emission
    if transmission > 0:
        ior = ext.get("KHR_materials_ior", {}).get("ior", 1.5)
        if roughness > 0:
            fail("material %s: rough glass is not one of the shared scenes' kinds" % name)
        return {"type": "dielectric", "int_ior": float(ior), "ext_ior": 1.0}, None
    if metallic >= 1.0:
        if roughness == 0:
            return {"type": "conductor", "material": "none"}, None
        return {"type": "roughconductor", "material": "none", "distribution": "ggx",
                "alpha": float(roughness) ** 2}, None
    if metallic == 0 and specular == 0:
        return {"type": "diffuse", "reflectance": rgb(base)}, None
    fail("material %s: not one of the five kinds of the shared README (diffuse needs metallic 0 and "
         "KHR_materials_specular specularFactor 0)" % name)


def write_ply(path, positions, normals, faces):
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\n"
                 "property float x\nproperty float y\nproperty float z\n"
                 "property float nx\nproperty float ny\nproperty float nz\n"
                 "element face %d\nproperty list uchar int vertex_indices\nend_header\n"
                 % (len(positions), len(faces))).encode())
        import numpy as np
        vertices = np.hstack([positions, normals]).astype("<f4")
        f.write(vertices.tobytes())
        rows = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<i4", (3,))])
        rows["n"] = 3
        rows["i"] = faces
        f.write(rows.tobytes())


def convert_gltf(np, path, folder):
    """The scene as a Mitsuba dict (without integrator, film and sampler), its PLY files written to folder."""
    try:
        with open(path) as f:
            gltf = json.load(f)
    except (OSError, ValueError) as e:
        fail("%s: %s" % (path, e))
    buffers = load_buffers(gltf, os.path.dirname(os.path.abspath(path)))
    scene = {"type": "scene"}
    camera = None
    shape_count = 0
    roots = gltf["scenes"][gltf.get("scene", 0)]["nodes"]
    stack = [(i, np.eye(4)) for i in reversed(roots)]
    while stack:
        index, parent = stack.pop()
        node = gltf["nodes"][index]
        world = parent @ node_matrix(np, node)
        for child in reversed(node.get("children", [])):
            stack.append((child, world))
        if "camera" in node and camera is None:
            c = gltf["cameras"][node["camera"]]
            if c.get("type") != "perspective":
                fail("%s: camera %d is not perspective" % (path, node["camera"]))
            camera = (world, c["perspective"]["yfov"])
        if "mesh" not in node:
            continue
        linear = world[:3, :3]
        normal_matrix = np.linalg.inv(linear).T
        mirrored = np.linalg.det(linear) < 0
        for primitive in gltf["meshes"][node["mesh"]]["primitives"]:
            if primitive.get("mode", 4) != 4:
                fail("%s: mesh %d: only triangle lists are supported here" % (path, node["mesh"]))
            p = read_accessor(np, gltf, buffers, primitive["attributes"]["POSITION"]).astype(np.float64)
            if "NORMAL" not in primitive["attributes"]:
                fail("%s: mesh %d: no NORMAL" % (path, node["mesh"]))
            n = read_accessor(np, gltf, buffers, primitive["attributes"]["NORMAL"]).astype(np.float64)
            if "indices" in primitive:
                faces = read_accessor(np, gltf, buffers, primitive["indices"]).astype(np.int64).reshape(-1, 3)
            else:
                faces = np.arange(len(p)).reshape(-1, 3)
            if mirrored:
                faces = faces[:, ::-1]
            p = p @ linear.T + world[:3, 3]
            n = n @ normal_matrix.T
            n /= np.linalg.norm(n, axis=1, keepdims=True)
            m_index = primitive.get("material")
            material = gltf["materials"][m_index] if m_index is not None else {}
            bsdf, emission = material_kind(material, material.get("name", str(m_index)))
            ply = os.path.join(folder, "shape%d.ply" % shape_count)
            write_ply(ply, p, n, faces)
            shape = {"type": "ply", "filename": ply, "bsdf": bsdf}
            if emission is not None:
                shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": [float(v) for v in emission]}}
            scene["shape%d" % shape_count] = shape
            shape_count += 1
    if camera is None:
        fail("%s: no camera node" % path)
    return scene, camera


def sensor(mi, np, camera, width, height, spp, sampler):
    world, yfov = camera
    origin = world[:3, 3]
    forward = world[:3, :3] @ np.array([0.0, 0.0, -1.0])  # glTF cameras look down local -Z, +Y up
    up = world[:3, :3] @ np.array([0.0, 1.0, 0.0])
    try:
        to_world = mi.ScalarTransform4f().look_at(origin=origin.tolist(), target=(origin + forward).tolist(), up=up.tolist())
    except TypeError:  # Mitsuba before 3.5: a static method
        to_world = mi.ScalarTransform4f.look_at(origin=origin.tolist(), target=(origin + forward).tolist(), up=up.tolist())
    return {"type": "perspective", "fov_axis": "y", "fov": math.degrees(yfov), "to_world": to_world,
            "near_clip": 0.01,
            "film": {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"},
                     "pixel_format": "rgb"},
            "sampler": {"type": sampler, "sample_count": spp}}


# ---------------------------------------------------------------------------------------------------------
# The shared README's metrics: a candidate, b the reference, N = 3 H W.

def metrics(np, a, b):
    a = a.astype(np.float64)
    b = b.astype(np.float64)
    nonfinite = int(np.count_nonzero(~np.isfinite(a)))
    a = np.where(np.isfinite(a), a, b)
    d = a - b
    y = np.array([0.2126, 0.7152, 0.0722])
    return {"relmse": float(np.mean(d * d / (b * b + 0.01))), "rmse": float(math.sqrt(np.mean(d * d))),
            "mae": float(np.mean(np.abs(d))), "lum_ratio": float(np.mean(a @ y) / np.mean(b @ y)),
            "nonfinite": nonfinite}


def box_downsample(np, image, k):
    h, w, c = image.shape
    return image.reshape(h // k, k, w // k, k, c).mean(axis=(1, 3))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scene", required=True, help="glTF file (one of ../shared/scenes)")
    parser.add_argument("--reference", required=True, help="reference.exr beside it")
    parser.add_argument("--size", type=int, default=256, help="image width and height (default 256)")
    parser.add_argument("--spp", default="4,16,64", help="comma-separated sample counts, one render each")
    parser.add_argument("--max-depth", type=int, default=16, help="Mitsuba max_depth: path segments (default 16)")
    parser.add_argument("--rr-depth", type=int, default=5, help="Mitsuba rr_depth (default 5)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the first render; each render its own")
    parser.add_argument("--variant", default="llvm_ad_rgb")
    parser.add_argument("--sampler", default="independent",
                        choices=["independent", "stratified", "multijitter", "orthogonal", "ldsampler"],
                        help="Mitsuba sampler (default independent, Mitsuba's own default)")
    parser.add_argument("--json", help="write the results here (default: stdout)")
    args = parser.parse_args()
    try:
        spps = sorted({int(s) for s in args.spp.split(",") if s.strip()})
    except ValueError:
        fail("--spp %s: expected comma-separated integers" % args.spp)
    if not spps or spps[0] < 1:
        fail("--spp %s: expected positive integers" % args.spp)

    find_libllvm()
    try:
        import numpy as np
        import mitsuba as mi
        import drjit as dr
    except ImportError as e:
        fail("%s (run tools/mitsuba_peer.sh, which makes a venv with mitsuba and numpy)" % e)
    try:
        mi.set_variant(args.variant)
    except Exception as e:  # drjit raises ImportError or RuntimeError when libLLVM is missing
        fail("variant %s: %s (DRJIT_LIBLLVM_PATH=%s)" % (args.variant, e, os.environ.get("DRJIT_LIBLLVM_PATH", "")))

    reference_bitmap = mi.Bitmap(args.reference)
    reference = np.array(reference_bitmap.convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, False))
    if reference.shape[0] % args.size or reference.shape[1] % args.size:
        fail("%s: %dx%d is not a multiple of --size %d" % (args.reference, reference.shape[1], reference.shape[0], args.size))
    if reference.shape[0] != args.size:
        reference = box_downsample(np, reference, reference.shape[0] // args.size)

    with tempfile.TemporaryDirectory(prefix="mitsuba_peer.") as folder:
        scene_dict, camera = convert_gltf(np, args.scene, folder)
        scene_dict["integrator"] = {"type": "path", "max_depth": args.max_depth, "rr_depth": args.rr_depth,
                                    "hide_emitters": False}
        scene_dict["sensor"] = sensor(mi, np, camera, args.size, args.size, spps[0], args.sampler)
        start = time.perf_counter()
        scene = mi.load_dict(scene_dict)
        load_seconds = time.perf_counter() - start

    def render(spp, seed):
        start = time.perf_counter()
        image = np.array(mi.render(scene, spp=spp, seed=seed))  # np.array waits for the kernel
        return image, time.perf_counter() - start

    # The first render of each shape of kernel JIT-compiles it (LLVM); one untimed render per sample count
    # keeps compilation out of the figures (Dr.Jit caches kernels, so a repeat at the same count reuses it).
    pixels = args.size * args.size
    points = []
    warmup_seconds = 0.0
    for i, spp in enumerate(spps):
        _, seconds = render(spp, args.seed + 1000 + i)
        warmup_seconds += seconds
        image, seconds = render(spp, args.seed + i)
        m = metrics(np, image, reference)
        m.update({"spp": spp, "seconds": seconds, "samples_per_second": pixels * spp / seconds})
        points.append(m)
        print("mitsuba_peer: %d spp: %.2f s, %.3f Msamples/s, relMSE %.6g" %
              (spp, seconds, m["samples_per_second"] * 1e-6, m["relmse"]), file=sys.stderr)

    rates = sorted(p["samples_per_second"] for p in points)
    n = len(rates)
    median = rates[n // 2] if n % 2 else 0.5 * (rates[n // 2 - 1] + rates[n // 2])
    result = {
        "renderer": "Mitsuba %s (%s)" % (mi.__version__, args.variant),
        "python": platform.python_version(),
        "libllvm": os.environ.get("DRJIT_LIBLLVM_PATH", ""),
        "threads": os.cpu_count(),
        "scene": args.scene, "reference": args.reference, "size": args.size,
        "max_depth": args.max_depth, "rr_depth": args.rr_depth,
        "load_seconds": load_seconds, "warmup_seconds": warmup_seconds,
        "samples_per_second": {"median": median, "min": rates[0], "max": rates[-1], "repeats": n},
        "points": points,
    }
    text = json.dumps(result, indent=1)
    if args.json:
        with open(args.json + ".tmp", "w") as f:
            f.write(text + "\n")
        os.replace(args.json + ".tmp", args.json)
    else:
        print(text)


if __name__ == "__main__":
    main()
