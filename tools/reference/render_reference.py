#!/usr/bin/env python3
"""Path-traced references for ssdo's scene files, rendered with Mitsuba 3.

Reads a scene file of the project (camera, OBJ meshes with their MTL Kd, glTF meshes
with their base colour and texture, spheres, quads, point lights in W/sr, a constant sky
or an equirectangular map), or a bare glTF 2.0 file (.gltf/.glb: its meshes, first
perspective camera and KHR_lights_punctual point lights, framed and lit as ssdo frames a
bare model where it has none), and renders it
with Mitsuba's path tracer: max_depth 2 is direct light with exact visibility, max_depth
3 adds one diffuse bounce. Every surface is Lambertian with the scene's albedo (MTL Ks
and roughness are ignored: the references are for the diffuse terms ssdo approximates)
and two-sided, as ssdo shades it. Sky maps are turned to ssdo's orientation.
Writes a linear half-float EXR and a JSON sidecar saying how it was made, with the
FNV-1a hash of every file it was made from (this script, the scene, its maps, meshes and
textures): `tests/eval.rs` fails when one of them has changed since, and
`check_references.py` renders each reference again at a low sample count to tell a
reference that still holds (it updates the hashes) from one to render again.

    render_reference.py SCENE.toml|SCENE.gltf|SCENE.glb OUT.exr [--width 640] [--height 360] [--depth 2]
                        [--spp 256] [--variant llvm_ad_rgb]
"""

import argparse
import base64
import json
import math
import os
import sys
import tempfile
import time
import tomllib

import numpy as np
import struct
import urllib.parse


# ssdo's equirectangular convention (glsl/common/sky.glsl, src/scene/sky.rs): u = 0.5
# looks down -Z and u grows towards +X, v = 0 is +Y. Mitsuba 3's envmap maps a local
# direction d to u = atan2(d.x, -d.z) / 2 pi, wrapped to [0, 1): u = 0 looks down -Z.
# The map's texel u therefore lies half a turn apart in the two, and the emitter's
# to_world turns it about +Y by this much (tests/eval.rs checks it on
# tests/scenes/orientation.toml, whose map has a coloured lobe towards each axis).
ENVMAP_TURN_DEGREES = 180.0

# The repository's root: inputs are named relative to it.
ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def fnv1a64(path):
    """The 64-bit FNV-1a hash of a file's bytes, as hex (tests/eval.rs computes the same)."""
    h = 0xCBF29CE484222325
    with open(path, "rb") as f:
        for byte in f.read():
            h = ((h ^ byte) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def inputs_of(scene_path, width, height, depth, light_filter):
    """Every file of the repository that making the scene's description reads, with its
    hash: this script, the scene file, and what the scene names (recorded by watching
    the files opened while the description is built, plus the sky map Mitsuba opens)."""
    import builtins

    opened = set()
    real_open = builtins.open

    def watching_open(file, mode="r", *args, **kwargs):
        if isinstance(file, (str, bytes, os.PathLike)) and "r" in mode and "+" not in mode:
            opened.add(os.path.abspath(os.fsdecode(file)))
        return real_open(file, mode, *args, **kwargs)

    builtins.open = watching_open
    try:
        description = build_scene(scene_path, width, height, depth, light_filter)
    finally:
        builtins.open = real_open
    sky = description.get("sky", {})
    if sky.get("type") == "envmap":
        opened.add(os.path.abspath(sky["filename"]))
    opened.add(os.path.abspath(__file__))
    inputs = {}
    for path in sorted(opened):
        rel = os.path.relpath(path, ROOT)
        if not rel.startswith("..") and os.path.isfile(path):
            inputs[rel.replace(os.sep, "/")] = fnv1a64(path)
    return description, inputs


def rgb(value, default):
    """A number (grey) or [r, g, b] from the scene file."""
    if value is None:
        return list(default)
    if isinstance(value, (int, float)):
        return [float(value)] * 3
    return [float(v) for v in value]


def transform_matrix(entry):
    """scale, then rotate (degrees about X, then Y, then Z), then translate: as
    src/scene/file.rs builds it."""
    s = entry.get("scale", 1.0)
    s = [float(s)] * 3 if isinstance(s, (int, float)) else [float(v) for v in s]
    rx, ry, rz = [math.radians(float(a)) for a in entry.get("rotate", [0, 0, 0])]
    t = [float(v) for v in entry.get("translate", [0, 0, 0])]
    cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
    rot_x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    rot_y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rot_z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    m = np.eye(4)
    m[:3, :3] = rot_z @ rot_y @ rot_x @ np.diag(s)
    m[:3, 3] = t
    return m


def read_mtl(path):
    """Kd of every material of an MTL file."""
    kd = {}
    current = None
    with open(path, encoding="utf-8") as f:
        for line in f:
            words = line.split("#")[0].split()
            if not words:
                continue
            if words[0] == "newmtl":
                current = " ".join(words[1:])
            elif words[0] == "Kd" and current is not None:
                values = [float(w) for w in words[1:4]]
                kd[current] = values * 3 if len(values) == 1 else values
    return kd


def read_obj(path):
    """Positions and, per (object, material), the triangles (fan-triangulated)."""
    positions = []
    groups = {}
    obj_name, material = "", None
    mtl = {}
    with open(path, encoding="utf-8") as f:
        for line in f:
            words = line.split("#")[0].split()
            if not words:
                continue
            tag = words[0]
            if tag == "v":
                positions.append([float(w) for w in words[1:4]])
            elif tag in ("o", "g"):
                obj_name = " ".join(words[1:])
            elif tag == "usemtl":
                material = " ".join(words[1:])
            elif tag == "mtllib":
                mtl_path = os.path.join(os.path.dirname(path), " ".join(words[1:]))
                if os.path.exists(mtl_path):
                    mtl.update(read_mtl(mtl_path))
            elif tag == "f":
                idx = []
                for corner in words[1:]:
                    k = int(corner.split("/")[0])
                    idx.append(k - 1 if k > 0 else len(positions) + k)
                for i in range(1, len(idx) - 1):
                    groups.setdefault((obj_name, material), []).append((idx[0], idx[i], idx[i + 1]))
    return np.array(positions, dtype=np.float64), groups, mtl


def write_ply(path, vertices, faces):
    """A binary little-endian PLY of triangles."""
    with open(path, "wb") as f:
        header = (
            "ply\nformat binary_little_endian 1.0\n"
            f"element vertex {len(vertices)}\nproperty float x\nproperty float y\nproperty float z\n"
            f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
        )
        f.write(header.encode("ascii"))
        f.write(np.asarray(vertices, dtype="<f4").tobytes())
        tri = np.empty(len(faces), dtype=[("n", "u1"), ("i", "<i4", 3)])
        tri["n"] = 3
        tri["i"] = faces
        f.write(tri.tobytes())


# --- glTF 2.0, read as src/scene/gltf_file.rs reads it ---------------------------------

GLTF_COMPONENTS = {5120: "i1", 5121: "u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
GLTF_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
# Normalised integers map to [0, 1] (unsigned) or [-1, 1] (signed), as the spec says.
GLTF_NORMALISE = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}


def read_gltf_file(path):
    """The JSON and buffers of a .gltf (external or data: buffers) or .glb."""
    with open(path, "rb") as f:
        data = f.read()
    blob = None
    if data[:4] == b"glTF":
        length = struct.unpack_from("<I", data, 12)[0]
        doc = json.loads(data[20 : 20 + length])
        rest = 20 + length
        if rest + 8 <= len(data) and data[rest + 4 : rest + 8] == b"BIN\0":
            blob = data[rest + 8 : rest + 8 + struct.unpack_from("<I", data, rest)[0]]
    else:
        doc = json.loads(data)
    buffers = []
    for b in doc.get("buffers", []):
        uri = b.get("uri")
        if uri is None:
            buffers.append(blob)
        elif uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            with open(os.path.join(os.path.dirname(path), urllib.parse.unquote(uri)), "rb") as f:
                buffers.append(f.read())
    return doc, buffers


def gltf_view_bytes(doc, buffers, view_index):
    v = doc["bufferViews"][view_index]
    off = v.get("byteOffset", 0)
    return buffers[v["buffer"]][off : off + v["byteLength"]], v.get("byteStride")


def gltf_accessor(doc, buffers, index):
    """Accessor `index` as a float64 array of shape (count, width)."""
    a = doc["accessors"][index]
    width = GLTF_WIDTH[a["type"]]
    dtype = np.dtype(GLTF_COMPONENTS[a["componentType"]])
    count = a["count"]
    if "bufferView" not in a:
        return np.zeros((count, width))
    raw, stride = gltf_view_bytes(doc, buffers, a["bufferView"])
    stride = stride or dtype.itemsize * width
    start = a.get("byteOffset", 0)
    out = np.empty((count, width))
    for k in range(count):
        out[k] = np.frombuffer(raw, dtype=dtype, count=width, offset=start + k * stride)
    if a.get("normalized") and a["componentType"] in GLTF_NORMALISE:
        out = np.maximum(out / GLTF_NORMALISE[a["componentType"]], -1.0)
    return out


def trs_matrix(node):
    """A node's local transform: its matrix, or translation * rotation * scale."""
    if "matrix" in node:
        return np.array(node["matrix"], dtype=np.float64).reshape(4, 4).T
    x, y, z, w = node.get("rotation", [0, 0, 0, 1])
    r = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )
    m = np.eye(4)
    m[:3, :3] = r @ np.diag(node.get("scale", [1, 1, 1]))
    m[:3, 3] = node.get("translation", [0, 0, 0])
    return m


def gltf_texture_file(doc, buffers, path, texture_index, tmp):
    """A file holding the texture's image (embedded images are written out)."""
    image = doc["images"][doc["textures"][texture_index]["source"]]
    if "uri" in image and not image["uri"].startswith("data:"):
        return os.path.join(os.path.dirname(path), urllib.parse.unquote(image["uri"]))
    if "uri" in image:
        data = base64.b64decode(image["uri"].split(",", 1)[1])
    else:
        data = gltf_view_bytes(doc, buffers, image["bufferView"])[0]
    ext = ".jpg" if image.get("mimeType") == "image/jpeg" else ".png"
    out = os.path.join(tmp, f"texture{texture_index}{ext}")
    with open(out, "wb") as f:
        f.write(data)
    return out


def read_gltf(path, tmp):
    """Triangles in world space per primitive with their albedo and base-colour texture,
    the first perspective camera and the point lights, as ssdo reads them."""
    doc, buffers = read_gltf_file(path)
    scenes = doc.get("scenes", [])
    if scenes:
        roots = scenes[doc.get("scene", 0)].get("nodes", [])
    else:
        children = {c for n in doc.get("nodes", []) for c in n.get("children", [])}
        roots = [i for i in range(len(doc.get("nodes", []))) if i not in children]
    lights_ext = doc.get("extensions", {}).get("KHR_lights_punctual", {}).get("lights", [])
    parts, camera, lights = [], None, []
    stack = [(r, np.eye(4)) for r in reversed(roots)]
    while stack:
        index, parent = stack.pop()
        node = doc["nodes"][index]
        world = parent @ trs_matrix(node)
        if "mesh" in node:
            for p in doc["meshes"][node["mesh"]]["primitives"]:
                mode = p.get("mode", 4)
                if mode not in (4, 5, 6):
                    continue
                pos = gltf_accessor(doc, buffers, p["attributes"]["POSITION"])
                idx = (
                    gltf_accessor(doc, buffers, p["indices"])[:, 0].astype(np.int64)
                    if "indices" in p
                    else np.arange(len(pos))
                )
                if mode == 5:
                    tri = [[idx[k - 2], idx[k - 1], idx[k]] if k % 2 == 0 else [idx[k - 1], idx[k - 2], idx[k]] for k in range(2, len(idx))]
                elif mode == 6:
                    tri = [[idx[0], idx[k - 1], idx[k]] for k in range(2, len(idx))]
                else:
                    tri = idx[: len(idx) // 3 * 3].reshape(-1, 3)
                uv = gltf_accessor(doc, buffers, p["attributes"]["TEXCOORD_0"]) if "TEXCOORD_0" in p["attributes"] else None
                material = doc["materials"][p["material"]] if "material" in p else {}
                pbr = material.get("pbrMetallicRoughness", {})
                base = pbr.get("baseColorFactor", [1, 1, 1, 1])[:3]
                metallic = min(max(pbr.get("metallicFactor", 1.0), 0.0), 1.0)
                albedo = [c * (1.0 - metallic) for c in base]
                texture = None
                info = pbr.get("baseColorTexture")
                if info is not None and info.get("texCoord", 0) == 0 and uv is not None:
                    texture = gltf_texture_file(doc, buffers, path, info["index"], tmp)
                world_pos = (np.c_[pos, np.ones(len(pos))] @ world.T)[:, :3]
                parts.append(
                    {
                        "name": material.get("name", ""),
                        "positions": world_pos,
                        "faces": np.array(tri, dtype=np.int64).reshape(-1, 3),
                        "uv": uv,
                        "albedo": albedo,
                        "texture": texture,
                    }
                )
        if camera is None and "camera" in node:
            cam = doc["cameras"][node["camera"]]
            if cam.get("type") == "perspective":
                p = cam["perspective"]
                forward = world[:3, :3] @ np.array([0.0, 0.0, -1.0])
                up = world[:3, :3] @ np.array([0.0, 1.0, 0.0])
                camera = {
                    "eye": world[:3, 3],
                    "forward": forward / np.linalg.norm(forward),
                    "up": up / np.linalg.norm(up),
                    "fov_y": math.degrees(p["yfov"]),
                    "near": p["znear"],
                    "far": p.get("zfar"),
                }
        light_ref = node.get("extensions", {}).get("KHR_lights_punctual", {}).get("light")
        if light_ref is not None:
            light = lights_ext[light_ref]
            if light.get("type") != "point":
                raise SystemExit(f"{path}: light {light.get('name', light_ref)} is a {light.get('type')} light; point lights only")
            colour = light.get("color", [1, 1, 1])
            lights.append({"position": world[:3, 3], "intensity": [c * light.get("intensity", 1.0) for c in colour]})
        for c in reversed(node.get("children", [])):
            stack.append((c, world))
    return parts, camera, lights


def write_ply_uv(path, vertices, faces, uv):
    """A binary PLY of triangles with per-vertex u, v."""
    with open(path, "wb") as f:
        header = (
            "ply\nformat binary_little_endian 1.0\n"
            f"element vertex {len(vertices)}\nproperty float x\nproperty float y\nproperty float z\n"
            "property float u\nproperty float v\n"
            f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
        )
        f.write(header.encode("ascii"))
        # Mitsuba's bitmap and glTF agree: v = 0 is the image's top row (checked by
        # rendering a checker both ways).
        f.write(np.c_[vertices, uv[:, 0], uv[:, 1]].astype("<f4").tobytes())
        tri = np.empty(len(faces), dtype=[("n", "u1"), ("i", "<i4", 3)])
        tri["n"] = 3
        tri["i"] = faces
        f.write(tri.tobytes())


def gltf_shapes(parts, tmp, prefix, albedo_of):
    """Mitsuba shapes of glTF primitives; `albedo_of(name, albedo)` applies overrides."""
    shapes = {}
    for i, part in enumerate(parts):
        albedo = [min(max(a, 0.0), 1.0) for a in albedo_of(part["name"], part["albedo"])]
        path = os.path.join(tmp, f"{prefix}_{i}.ply")
        if part["texture"] is not None:
            import mitsuba as mi

            write_ply_uv(path, part["positions"], part["faces"], part["uv"])
            # ssdo multiplies the sRGB texture, decoded to linear, by the albedo. Mitsuba
            # has no product of textures, so the product is baked into a linear EXR.
            texels = mi.Bitmap(part["texture"]).convert(
                mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32, srgb_gamma=False
            )
            baked = (np.array(texels) * np.array(albedo, dtype=np.float32)).astype(np.float32)
            baked_path = os.path.join(tmp, f"{prefix}_{i}_albedo.exr")
            mi.Bitmap(baked).write(baked_path)
            reflectance = {
                "type": "bitmap",
                "filename": baked_path,
                "raw": True,
                "filter_type": "bilinear",
                "wrap_mode": "repeat",
            }
            bsdf = two_sided({"type": "diffuse", "reflectance": reflectance})
        else:
            write_ply(path, part["positions"], part["faces"])
            bsdf = diffuse(albedo)
        shapes[f"{prefix}_{i}"] = {"type": "ply", "filename": path, "bsdf": bsdf}
    return shapes


def bare_gltf_scene(path, tmp):
    """What ssdo makes of a bare glTF file: its camera or the framing camera, its lights
    or the key light, a constant sky of 0.6 (src/scene/file.rs, load_bare_gltf)."""
    parts, camera, lights = read_gltf(path, tmp)
    points = np.concatenate([p["positions"] for p in parts])
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = (lo + hi) * 0.5
    radius = max(np.linalg.norm(hi - lo) * 0.5, 1e-6)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    if camera is not None:
        eye = camera["eye"]
        extent = max(np.linalg.norm(hi - lo), 1e-3)
        ahead = max(float(np.dot(centre - eye, camera["forward"])), extent * 0.01)
        farthest = max(np.linalg.norm(c - eye) for c in corners)
        cam = {
            "eye": list(eye),
            "target": list(eye + camera["forward"] * ahead),
            "up": list(camera["up"]),
            "fov_y": camera["fov_y"],
            "near": camera["near"],
            "far": camera["far"] if camera["far"] is not None else max(farthest * 1.5, camera["near"] * 10),
        }
    else:
        distance = radius / math.sin(math.radians(20.0)) * 1.1
        direction = np.array([0.35, 0.3, 1.0]) / np.linalg.norm([0.35, 0.3, 1.0])
        cam = {
            "eye": list(centre + direction * distance),
            "target": list(centre),
            "up": [0, 1, 0],
            "fov_y": 40.0,
            "near": max(distance - radius * 1.5, distance * 1e-3),
            "far": (distance + radius) * 4.0,
        }
    if not lights:
        pos = centre + np.array([radius * 1.5, radius * 3.0, radius * 2.0])
        d2 = float(np.sum((pos - centre) ** 2))
        lights = [{"position": pos, "intensity": [2.0 * d2] * 3}]
    scene = {
        "camera": cam,
        "sky": {"radiance": 0.6},
        "light": [{"position": [float(v) for v in l["position"]], "intensity": l["intensity"]} for l in lights],
    }
    return scene, parts


def diffuse(albedo):
    return two_sided({"type": "diffuse", "reflectance": {"type": "rgb", "value": albedo}})


def two_sided(bsdf):
    """ssdo shades both sides of every surface (a face seen from behind takes the flipped
    normal), so a mesh wound inwards, common in downloaded OBJ files, is lit as wound
    outwards; Mitsuba's BSDFs are one-sided (black from behind) unless wrapped."""
    return {"type": "twosided", "bsdf": bsdf}


def is_gltf(path):
    return path.lower().endswith((".gltf", ".glb"))


def build_scene(scene_path, width, height, depth, light_filter):
    tmp = tempfile.mkdtemp(prefix="ssdo-ref-")
    bare_parts = None
    if is_gltf(scene_path):
        scene, bare_parts = bare_gltf_scene(scene_path, tmp)
    else:
        with open(scene_path, "rb") as f:
            scene = tomllib.load(f)
    base = os.path.dirname(os.path.abspath(scene_path))
    cam = scene["camera"]
    import mitsuba as mi

    result = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": depth, "hide_emitters": False},
        "sensor": {
            "type": "perspective",
            "fov_axis": "y",
            "fov": float(cam.get("fov_y", 45.0)),
            "near_clip": float(cam.get("near", 0.05)),
            "far_clip": float(cam.get("far", 100.0)),
            # look_at gives the same right-handed, Y-up view as ssdo's camera.
            "to_world": mi.ScalarTransform4f.look_at(
                origin=cam["eye"], target=cam["target"], up=cam.get("up", [0, 1, 0])
            ),
            "film": {
                "type": "hdrfilm",
                "width": width,
                "height": height,
                "pixel_format": "rgb",
                "rfilter": {"type": "box"},
            },
        },
    }
    sky = scene.get("sky", {})
    if "radiance" in sky:
        result["sky"] = {"type": "constant", "radiance": {"type": "rgb", "value": rgb(sky["radiance"], (0, 0, 0))}}
    elif "map" in sky:
        result["sky"] = {
            "type": "envmap",
            "filename": os.path.join(base, sky["map"]),
            "scale": float(sky.get("scale", 1.0)),
            "to_world": mi.ScalarTransform4f.rotate([0, 1, 0], ENVMAP_TURN_DEGREES),
        }
    for i, light in enumerate(scene.get("light", [])):
        if light_filter is not None and i not in light_filter:
            continue
        result[f"light{i}"] = {
            "type": "point",
            "position": [float(v) for v in light["position"]],
            "intensity": {"type": "rgb", "value": rgb(light["intensity"], (0, 0, 0))},
        }
    if bare_parts is not None:
        result.update(gltf_shapes(bare_parts, tmp, "gltf", lambda name, albedo: albedo))
    for m_i, mesh in enumerate(scene.get("mesh", [])):
        if "gltf" in mesh:
            parts, _, _ = read_gltf(os.path.join(base, mesh["gltf"]), tmp)
            m = transform_matrix(mesh)
            for part in parts:
                part["positions"] = (np.c_[part["positions"], np.ones(len(part["positions"]))] @ m.T)[:, :3]
            overrides = mesh.get("materials", {})

            def albedo_of(name, albedo, mesh=mesh, overrides=overrides):
                if "albedo" in mesh:
                    albedo = rgb(mesh["albedo"], albedo)
                if name in overrides and "albedo" in overrides[name]:
                    albedo = rgb(overrides[name]["albedo"], albedo)
                return albedo

            result.update(gltf_shapes(parts, tmp, f"mesh{m_i}", albedo_of))
            continue
        positions, groups, mtl = read_obj(os.path.join(base, mesh["obj"]))
        m = transform_matrix(mesh)
        world = (np.c_[positions, np.ones(len(positions))] @ m.T)[:, :3]
        exclude = set(mesh.get("exclude", []))
        overrides = mesh.get("materials", {})
        for g_i, ((obj_name, material), faces) in enumerate(groups.items()):
            if obj_name in exclude:
                continue
            albedo = mtl.get(material, [0.8, 0.8, 0.8])
            if "albedo" in mesh:
                albedo = rgb(mesh["albedo"], albedo)
            if material in overrides and "albedo" in overrides[material]:
                albedo = rgb(overrides[material]["albedo"], albedo)
            # Albedo above 1 would create energy; ssdo clamps the same way.
            albedo = [min(max(a, 0.0), 1.0) for a in albedo]
            faces = np.array(faces, dtype=np.int64)
            used = np.unique(faces)
            remap = np.full(len(world), -1, dtype=np.int64)
            remap[used] = np.arange(len(used))
            path = os.path.join(tmp, f"mesh{m_i}_{g_i}.ply")
            write_ply(path, world[used], remap[faces])
            result[f"mesh{m_i}_{g_i}"] = {"type": "ply", "filename": path, "bsdf": diffuse(albedo)}
    for i, sphere in enumerate(scene.get("sphere", [])):
        result[f"sphere{i}"] = {
            "type": "sphere",
            "center": [float(v) for v in sphere["center"]],
            "radius": float(sphere["radius"]),
            "bsdf": diffuse(rgb(sphere.get("albedo"), (0.8, 0.8, 0.8))),
        }
    for i, quad in enumerate(scene.get("quad", [])):
        o, u, v = (np.array(quad[k], dtype=np.float64) for k in ("origin", "edge_u", "edge_v"))
        path = os.path.join(tmp, f"quad{i}.ply")
        write_ply(path, [o, o + u, o + u + v, o + v], [[0, 1, 2], [0, 2, 3]])
        result[f"quad{i}"] = {
            "type": "ply",
            "filename": path,
            "bsdf": diffuse(rgb(quad.get("albedo"), (0.8, 0.8, 0.8))),
        }
    return result


def lights_of(scene_path, override):
    """Which lights are on: --lights, else the scene's [settings] lights, else all."""
    if override is not None:
        text = override
    elif is_gltf(scene_path):
        text = "all"
    else:
        with open(scene_path, "rb") as f:
            settings = tomllib.load(f).get("settings", {})
        text = settings.get("lights", "all")
        if isinstance(text, list):
            text = ",".join(str(v) for v in text)
    text = str(text).strip().lower()
    if text == "all":
        return None
    if text in ("none", ""):
        return set()
    return {int(v) for v in text.split(",")}


# The most samples per pixel one call to mi.render takes: the coloured environment at
# depth 3, 640x360, in one call of 2048 samples came out 16 % below its blue in calls
# of 64 to 2048 samples at 320x180 or of 64 at 640x360, which agreed with each other to
# 0.01 %. Passes of at most this many samples, each with its own seed, averaged.
SAMPLES_PER_PASS = 256


def render_in_passes(mi, scene, spp):
    """The image of `spp` samples per pixel, the mean of passes of at most
    SAMPLES_PER_PASS samples with seeds 1, 2, ..."""
    import numpy as np

    counts = [SAMPLES_PER_PASS] * (spp // SAMPLES_PER_PASS) + ([spp % SAMPLES_PER_PASS] if spp % SAMPLES_PER_PASS else [])
    total = None
    for seed, count in enumerate(counts, start=1):
        image = np.array(mi.render(scene, spp=count, seed=seed), dtype=np.float64)
        total = image * count if total is None else total + image * count
    return mi.TensorXf((total / spp).astype(np.float32))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scene")
    parser.add_argument("out")
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=360)
    parser.add_argument("--depth", type=int, default=2, help="max_depth: 2 direct only, 3 one bounce")
    parser.add_argument("--spp", type=int, default=256)
    parser.add_argument("--lights", default=None, help="all, none or indices (default: the scene's settings)")
    parser.add_argument("--variant", default="llvm_ad_rgb")
    args = parser.parse_args()

    import mitsuba as mi

    mi.set_variant(args.variant)
    start = time.time()
    description, inputs = inputs_of(
        args.scene, args.width, args.height, args.depth, lights_of(args.scene, args.lights)
    )
    scene = mi.load_dict(description)
    image = render_in_passes(mi, scene, args.spp)
    bitmap = mi.Bitmap(image).convert(component_format=mi.Struct.Type.Float16)
    out = os.path.abspath(args.out)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    tmp_out = out + ".tmp.exr"
    bitmap.write(tmp_out)
    os.replace(tmp_out, out)
    sidecar = {
        "scene": os.path.relpath(os.path.abspath(args.scene), os.path.dirname(out)),
        "width": args.width,
        "height": args.height,
        "max_depth": args.depth,
        "spp": args.spp,
        "lights": args.lights or "scene settings",
        "integrator": "path",
        "variant": args.variant,
        "mitsuba": mi.__version__,
        "seconds": round(time.time() - start, 1),
        "inputs": inputs,
    }
    with open(out[:-4] + ".json", "w", encoding="utf-8") as f:
        json.dump(sidecar, f, indent=2)
        f.write("\n")
    print(f"wrote {out} ({args.width}x{args.height}, max_depth {args.depth}, {args.spp} spp, {sidecar['seconds']} s)")
    # Release Dr.Jit's arrays before it shuts down (it reports live ones otherwise).
    del image, bitmap, scene
    import gc

    gc.collect()


if __name__ == "__main__":
    sys.exit(main())
