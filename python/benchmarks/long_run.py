#!/usr/bin/env python3
"""Many frames in one loop: resident memory and time per frame, and the last frame against
a fresh renderer's. Usage: python/benchmarks/long_run.py [--frames 100000] [--backend compute]

The scene is a lit sphere of 2 304 triangles at 64x48 (the pytest suite's 10 000-frame test
at ten times the length), with color, depth and object ids read back every frame."""

import argparse
import os
import time

import numpy as np

import tilelight


def resident_mib():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def sphere(around=48, rings=24):
    theta = np.pi * np.arange(1, rings) / rings
    phi = 2 * np.pi * np.arange(around) / around
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    ring = np.stack([st * np.cos(phi), np.broadcast_to(ct, (rings - 1, around)), -st * np.sin(phi)], -1).reshape(-1, 3)
    v = np.concatenate([[[0, 1, 0]], ring, [[0, -1, 0]]]).astype(np.float32)
    j, jn = np.arange(around), (np.arange(around) + 1) % around
    faces = [np.stack([np.zeros(around, int), 1 + j, 1 + jn], 1)]
    for r in range(rings - 2):
        a, b = 1 + r * around, 1 + (r + 1) * around
        faces += [np.stack([a + j, b + j, b + jn], 1), np.stack([a + j, b + jn, a + jn], 1)]
    faces.append(np.stack([1 + (rings - 2) * around + j, np.full(around, len(v) - 1), 1 + (rings - 2) * around + jn], 1))
    return v, np.concatenate(faces).astype(np.int32)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=100_000)
    ap.add_argument("--backend", default="compute")
    args = ap.parse_args()
    v, f = sphere()
    scene = tilelight.Scene(64, 48)
    scene.add_mesh(v, f, normals=v.copy(), material=tilelight.Material(diffuse=(0.7, 0.3, 0.2), specular=(0.5,) * 3, shininess=30))
    scene.add_light(tilelight.ambient_light())
    scene.add_light(tilelight.point_light((2, 3, 2), diffuse=(6, 6, 6)))
    camera = tilelight.Camera.look_at((1.5, 1.0, 3.5))
    renderer = tilelight.Renderer(args.backend)
    gpu = renderer.upload(scene)
    outputs = ("color", "depth", "object_ids")
    for _ in range(200):
        frame = renderer.render(gpu, camera, outputs=outputs)
    start, warm = time.perf_counter(), resident_mib()
    print(f"{tilelight.devices()[0]['name']}, {args.backend}: resident {warm:.1f} MiB after 200 warm frames")
    step = max(args.frames // 10, 1)
    for k in range(1, args.frames + 1):
        frame = renderer.render(gpu, camera, outputs=outputs)
        if k % step == 0:
            elapsed = time.perf_counter() - start
            print(f"{k:>7} frames: {elapsed:7.1f} s ({1e3 * elapsed / k:.2f} ms a frame), resident {resident_mib():.1f} MiB")
    grown = resident_mib() / warm
    fresh = tilelight.Renderer(args.backend)
    expected = fresh.render(fresh.upload(scene), camera, outputs=outputs)
    same = all(np.array_equal(frame[n], expected[n]) for n in outputs)
    print(f"resident {grown:.4f}x the warm value; last frame equals a fresh renderer's: {same}")


if __name__ == "__main__":
    main()
