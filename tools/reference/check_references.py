#!/usr/bin/env python3
"""Checks every reference of tests/references/ against what render_reference.py makes of
its scene today, and records the files it was checked against.

Each reference is rendered again at half its width and height, twice with few samples
and two seeds, and compared with the committed EXR averaged over 2 x 2 pixels: a
reference holds when the means of its channels agree within 1 % and the mean difference
of its 8 x 8 blocks is within the noise the two renders show (their own difference) plus
0.5 % of the image's mean. A changed scene, map or shading convention moves them by far
more (a reference made with one-sided surfaces: 28 %). A reference that holds
gets the current hashes of its inputs in its sidecar (`inputs`, which tests/eval.rs
checks) and a `checked` entry saying how; one that does not is listed, and the script
exits 1: render it again with make_references.sh.

    check_references.py [NAME ...] [--spp 32]
"""

import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import render_reference  # noqa: E402

REFERENCES = os.path.join(render_reference.ROOT, "tests", "references")
CHANNEL_TOLERANCE = 0.01
BLOCK_MARGIN = 0.005


def read_exr(mi, path):
    return np.array(mi.Bitmap(path).convert(component_format=mi.Struct.Type.Float32))[..., :3]


def blocks(image, side):
    h, w = (image.shape[0] // side) * side, (image.shape[1] // side) * side
    return image[:h, :w].reshape(h // side, side, w // side, side, 3).mean(axis=(1, 3))


def check(mi, name, spp):
    sidecar_path = os.path.join(REFERENCES, name + ".json")
    with open(sidecar_path, encoding="utf-8") as f:
        sidecar = json.load(f)
    scene = os.path.normpath(os.path.join(REFERENCES, sidecar["scene"]))
    lights = None if sidecar.get("lights", "scene settings") == "scene settings" else sidecar["lights"]
    width, height = sidecar["width"] // 2, sidecar["height"] // 2
    description, inputs = render_reference.inputs_of(
        scene, width, height, sidecar["max_depth"], render_reference.lights_of(scene, lights)
    )
    scene = mi.load_dict(description)
    a, b = (np.array(mi.render(scene, spp=spp, seed=seed))[..., :3] for seed in (101, 102))
    fresh = (a + b) / 2
    committed = blocks(read_exr(mi, os.path.join(REFERENCES, name + ".exr")), 2)[:height, :width]
    mean = committed.mean(axis=(0, 1))
    scale = max(committed.mean(), 1e-6)
    channel = np.abs(fresh.mean(axis=(0, 1)) - mean) / np.maximum(mean, 1e-6)
    block = np.abs(blocks(fresh, 8) - blocks(committed, 8)).mean() / scale
    # E|A - B| is twice E|(A + B)/2 - R| for a noiseless R: the difference of the two
    # renders allows the mean's noise twice over.
    tolerance = np.abs(blocks(a, 8) - blocks(b, 8)).mean() / scale + BLOCK_MARGIN
    holds = bool(channel.max() <= CHANNEL_TOLERANCE and block <= tolerance)
    print(
        f"{name:24s} channel means {channel.max():.4f} (<= {CHANNEL_TOLERANCE}), "
        f"8x8 blocks {block:.4f} (<= {tolerance:.4f}): {'holds' if holds else 'STALE'}",
        flush=True,
    )
    if holds:
        sidecar["inputs"] = inputs
        sidecar["checked"] = {
            "size": f"{width}x{height}",
            "spp": spp,
            "channel_mean_difference": round(float(channel.max()), 4),
            "block_mean_difference": round(float(block), 4),
            "block_tolerance": round(float(tolerance), 4),
        }
        tmp = sidecar_path + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            json.dump(sidecar, f, indent=2)
            f.write("\n")
        os.replace(tmp, sidecar_path)
    return holds


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help="references to check (default: all)")
    parser.add_argument("--spp", type=int, default=32)
    parser.add_argument("--variant", default="llvm_ad_rgb")
    args = parser.parse_args()
    import mitsuba as mi

    mi.set_variant(args.variant)
    names = args.names or sorted(n[:-5] for n in os.listdir(REFERENCES) if n.endswith(".json"))
    stale = [n for n in names if not check(mi, n, args.spp)]
    # Release Dr.Jit's arrays before it shuts down (it reports live ones otherwise).
    import gc

    gc.collect()
    if stale:
        print("stale (render again with tools/reference/make_references.sh): " + ", ".join(stale))
        sys.exit(1)


if __name__ == "__main__":
    main()
