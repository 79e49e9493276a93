#!/usr/bin/env python3
"""The Python package's per-frame overhead over the Rust API, measured in one process.

For each case, rounds alternate between the two sides on one renderer and one uploaded
scene: `Renderer.render` from Python (the frame, then its outputs copied into new numpy
arrays), and the same frames rendered by the Rust API alone (`Renderer._rust_frame_times`:
`render_into` into one reused frame, timed in Rust, the GIL released). It prints each
side's median warm frame, their ratio and their difference.

Cases: the bench suite's `medium` scene (1920x1080, 500 k triangles), and the bunny at
64x64. Usage: python/benchmarks/overhead.py [--frames 10] [--rounds 5] [--backend compute]
"""

import argparse
import statistics
import time
from pathlib import Path

import tilelight

ROOT = Path(__file__).resolve().parents[2]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=10)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--backend", default="compute")
    args = parser.parse_args()
    renderer = tilelight.Renderer(args.backend)
    bunny = tilelight.load_scene(ROOT / "examples" / "bunny.toml")
    cases = [
        ("medium 1920x1080", tilelight.suite_scene("medium"), None, ("color",)),
        ("bunny 64x64", bunny, (64, 64), ("color",)),
        ("bunny 64x64, color+depth+ids", bunny, (64, 64), ("color", "depth", "object_ids")),
    ]
    print(f"device: {tilelight.devices()[0]['name']}, backend {args.backend}, {args.rounds} rounds of {args.frames} frames")
    print("| case | Rust API (ms) | Python (ms) | Python ÷ Rust | Python − Rust (ms) |")
    print("|---|---|---|---|---|")
    for name, scene, size, outputs in cases:
        gpu_scene = renderer.upload(scene)
        width, height = size or scene.size
        camera = scene.camera
        renderer.render(gpu_scene, camera, width, height, outputs=outputs)  # warm
        rust, python = [], []
        for _ in range(args.rounds):
            rust += renderer._rust_frame_times(gpu_scene, camera, width, height, outputs=list(outputs), frames=args.frames)
            for _ in range(args.frames):
                start = time.perf_counter()
                renderer.render(gpu_scene, camera, width, height, outputs=outputs)
                python.append((time.perf_counter() - start) * 1e3)
        r, p = statistics.median(rust), statistics.median(python)
        print(f"| {name} | {r:.3f} | {p:.3f} | {p / r:.3f} | {p - r:+.3f} |")


if __name__ == "__main__":
    main()
