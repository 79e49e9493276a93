#!/usr/bin/env python3
"""`Renderer.render_many` against a loop of `Renderer.render`, measured in one process.

`render_many` begins each frame on the device before the one before it is read back and
handed out, so the readback (the copies out of mapped memory, the arrays) and whatever
the caller does with a frame overlap the next frame's rendering. A loop of `render`
renders, reads back and hands out one frame after the other. Rounds alternate between
the two on one renderer and one uploaded scene, the same orbit of cameras each round; it
prints each side's median time a frame and their ratio, for frames used for nothing and
for frames each saved as a PNG (Pillow, to memory) as a dataset script would.

Usage: python/benchmarks/render_many.py [--frames 12] [--rounds 5] [--backend compute]
"""

import argparse
import io
import math
import statistics
import time
from pathlib import Path

import numpy as np
import tilelight

ROOT = Path(__file__).resolve().parents[2]


def save_png(frame):
    from PIL import Image

    Image.fromarray(frame["color"]).save(io.BytesIO(), format="PNG", compress_level=1)


def orbit(scene, n, width, height):
    """`n` cameras turned about the world's y axis from the scene's, 0.3 radians in all."""
    k = scene.camera.intrinsics(width, height)
    pose = scene.camera.camera_to_world("opencv")
    cameras = []
    for i in range(n):
        a = 0.3 * i / n
        turn = np.eye(4)
        turn[0, 0], turn[0, 2], turn[2, 0], turn[2, 2] = math.cos(a), math.sin(a), -math.sin(a), math.cos(a)
        cameras.append(tilelight.Camera.from_intrinsics(k, turn @ pose, near=scene.camera.near, far=scene.camera.far))
    return cameras


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=12)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--backend", default="compute")
    args = parser.parse_args()
    renderer = tilelight.Renderer(args.backend)
    bunny = tilelight.load_scene(ROOT / "examples" / "bunny.toml")
    cases = [
        ("bunny 1024x1024, color+depth+ids", bunny, (1024, 1024), ("color", "depth", "object_ids")),
        ("bunny 256x256, color", bunny, (256, 256), ("color",)),
        ("medium 1920x1080, color", tilelight.suite_scene("medium"), (1920, 1080), ("color",)),
    ]
    device = tilelight.devices()[0]["name"] if args.backend != "cpu" else "host"
    print(f"device: {device}, backend {args.backend}, {args.rounds} rounds of {args.frames} frames")
    print("| case | with each frame | loop of render (ms) | render_many (ms) | render_many ÷ loop |")
    print("|---|---|---|---|---|")
    for name, scene, (width, height), outputs in cases:
        gpu_scene = renderer.upload(scene)
        cameras = orbit(scene, args.frames, width, height)
        renderer.render(gpu_scene, cameras[0], width, height, outputs=outputs)  # warm
        for use_name, use in [("nothing", lambda frame: None), ("PNG saved", save_png)]:
            loop, many = [], []
            for _ in range(args.rounds):
                start = time.perf_counter()
                for camera in cameras:
                    use(renderer.render(gpu_scene, camera, width, height, outputs=outputs))
                loop.append((time.perf_counter() - start) * 1e3 / len(cameras))
                start = time.perf_counter()
                for frame in renderer.render_many(gpu_scene, cameras, width, height, outputs=outputs):
                    use(frame)
                many.append((time.perf_counter() - start) * 1e3 / len(cameras))
            l, m = statistics.median(loop), statistics.median(many)
            print(f"| {name} | {use_name} | {l:.2f} | {m:.2f} | {m / l:.3f} |", flush=True)


if __name__ == "__main__":
    main()
