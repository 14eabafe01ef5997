#!/usr/bin/env python3
"""Path-traced references for ssdo's scene files, rendered with Mitsuba 3.

Reads a scene file of the project (camera, OBJ meshes with their MTL Kd, spheres,
quads, point lights in W/sr, a constant sky or an equirectangular map) and renders it
with Mitsuba's path tracer: max_depth 2 is direct light with exact visibility, max_depth
3 adds one diffuse bounce. Every surface is Lambertian with the scene's albedo (MTL Ks
and roughness are ignored: the references are for the diffuse terms ssdo approximates).
Writes a linear half-float EXR and a JSON sidecar saying how it was made.

    render_reference.py SCENE.toml OUT.exr [--width 640] [--height 360] [--depth 2]
                        [--spp 256] [--variant llvm_ad_rgb]
"""

import argparse
import json
import math
import os
import sys
import tempfile
import time
import tomllib

import numpy as np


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


def diffuse(albedo):
    return {"type": "diffuse", "reflectance": {"type": "rgb", "value": albedo}}


def build_scene(scene_path, width, height, depth, light_filter):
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
        # ssdo's equirectangular convention: u = 0.5 looks down -Z and grows towards +X,
        # v = 0 is +Y. Mitsuba's envmap puts u = 0.5 at +X... (see README: sky maps).
        result["sky"] = {
            "type": "envmap",
            "filename": os.path.join(base, sky["map"]),
            "scale": float(sky.get("scale", 1.0)),
            "to_world": mi.ScalarTransform4f.rotate([0, 1, 0], 90),
        }
    for i, light in enumerate(scene.get("light", [])):
        if light_filter is not None and i not in light_filter:
            continue
        result[f"light{i}"] = {
            "type": "point",
            "position": [float(v) for v in light["position"]],
            "intensity": {"type": "rgb", "value": rgb(light["intensity"], (0, 0, 0))},
        }
    tmp = tempfile.mkdtemp(prefix="ssdo-ref-")
    for m_i, mesh in enumerate(scene.get("mesh", [])):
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
    description = build_scene(args.scene, args.width, args.height, args.depth, lights_of(args.scene, args.lights))
    scene = mi.load_dict(description)
    image = mi.render(scene, spp=args.spp, seed=1)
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
