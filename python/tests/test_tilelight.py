"""The Python package against the command line and against itself: the same bytes as the
CLI, scenes from arrays equal to scenes from files, every output's shape and dtype, reuse of
the caller's arrays, memory flat over 10 000 frames, errors as exceptions, threads.

Validation layers are on wherever a Vulkan backend renders: any message raises."""

import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest

import tilelight

ROOT = Path(__file__).resolve().parents[2]
LECTURE = ROOT / "examples" / "lecture.toml"


def cli() -> Path:
    """The command line to compare with: $TILELIGHT_CLI, else the release or debug build."""
    for candidate in [os.environ.get("TILELIGHT_CLI"), ROOT / "target/release/tilelight", ROOT / "target/debug/tilelight"]:
        if candidate and Path(candidate).is_file():
            return Path(candidate)
    pytest.fail("no tilelight binary: build it (cargo build) or set TILELIGHT_CLI")


def read_png(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"))


@pytest.fixture(scope="module")
def compute():
    return tilelight.Renderer("compute", validation=True)


@pytest.fixture(scope="module")
def cpu():
    return tilelight.Renderer("cpu")


def uv_sphere(around=48, rings=24):
    """A unit sphere's vertices, faces and normals (the normals are the positions)."""
    vertices = [(0.0, 1.0, 0.0)]
    for r in range(1, rings):
        theta = np.pi * r / rings
        for a in range(around):
            phi = 2 * np.pi * a / around
            vertices.append((np.sin(theta) * np.cos(phi), np.cos(theta), -np.sin(theta) * np.sin(phi)))
    vertices.append((0.0, -1.0, 0.0))
    v = np.asarray(vertices, dtype=np.float32)
    faces = []
    ring = lambda r, a: 1 + (r - 1) * around + a % around
    for a in range(around):
        faces.append((0, ring(1, a), ring(1, a + 1)))
    for r in range(1, rings - 1):
        for a in range(around):
            faces.append((ring(r, a), ring(r + 1, a), ring(r + 1, a + 1)))
            faces.append((ring(r, a), ring(r + 1, a + 1), ring(r, a + 1)))
    last = len(v) - 1
    for a in range(around):
        faces.append((ring(rings - 1, a), last, ring(rings - 1, a + 1)))
    return v, np.asarray(faces, dtype=np.int32), v.copy()


def test_the_lecture_renders_the_bytes_of_the_command_line(tmp_path, compute, cpu):
    scene = tilelight.load_scene(LECTURE)
    for backend, renderer in [("compute", compute), ("cpu", cpu)]:
        png = tmp_path / f"{backend}.png"
        subprocess.run([str(cli()), "render", str(LECTURE), "-o", str(png), "--backend", backend], check=True)
        frame = renderer.render(renderer.upload(scene), scene.camera)
        assert frame["color"].shape == (600, 800, 3)
        assert np.array_equal(frame["color"], read_png(png)), backend


def scene_toml(obj: Path) -> str:
    return f"""
[output]
width = 96
height = 72
background = [0.05, 0.1, 0.2]
[camera]
eye = [1.5, 1.0, 3.5]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov_y = 45.0
near = 0.1
far = 50.0
[[light]]
type = "ambient"
ambient = [0.2, 0.2, 0.2]
[[light]]
type = "point"
position = [2.0, 3.0, 2.0]
ambient = [0.0, 0.0, 0.0]
diffuse = [6.0, 6.0, 6.0]
specular = [4.0, 4.0, 4.0]
[[light]]
type = "directional"
direction = [-1.0, -0.5, -0.2]
ambient = [0.0, 0.0, 0.0]
diffuse = [0.3, 0.3, 0.2]
specular = [0.3, 0.3, 0.2]
[[object]]
mesh = "{obj.name}"
translate = [0.25, 0.0, -0.5]
[object.material]
ambient = [0.7, 0.3, 0.2]
diffuse = [0.7, 0.3, 0.2]
specular = [0.5, 0.5, 0.5]
shininess = 30.0
"""


def array_scene():
    vertices, faces, normals = uv_sphere()
    scene = tilelight.Scene(96, 72, background=(0.05, 0.1, 0.2))
    transform = np.eye(4, dtype=np.float32)
    transform[:3, 3] = (0.25, 0.0, -0.5)
    material = tilelight.Material(diffuse=(0.7, 0.3, 0.2), specular=(0.5, 0.5, 0.5), shininess=30.0)
    object_id = scene.add_mesh(vertices, faces, normals=normals, material=material, transform=transform)
    scene.add_light(tilelight.ambient_light((0.2, 0.2, 0.2)))
    scene.add_light(tilelight.point_light((2.0, 3.0, 2.0), diffuse=(6.0, 6.0, 6.0), specular=(4.0, 4.0, 4.0)))
    scene.add_light(tilelight.directional_light((-1.0, -0.5, -0.2), diffuse=(0.3, 0.3, 0.2)))
    camera = tilelight.Camera.look_at((1.5, 1.0, 3.5), (0.0, 0.0, 0.0), fov_y=45.0, near=0.1, far=50.0)
    return scene, camera, object_id


def test_a_scene_from_arrays_equals_the_same_scene_from_a_file(tmp_path, compute, cpu):
    vertices, faces, normals = uv_sphere()
    obj = tmp_path / "sphere.obj"
    with open(obj, "w") as f:
        for v in vertices:
            f.write("v %.9g %.9g %.9g\n" % tuple(v))
        for n in normals:
            f.write("vn %.9g %.9g %.9g\n" % tuple(n))
        for t in faces + 1:
            f.write("f %d//%d %d//%d %d//%d\n" % (t[0], t[0], t[1], t[1], t[2], t[2]))
    toml = tmp_path / "scene.toml"
    toml.write_text(scene_toml(obj))
    from_file = tilelight.load_scene(toml)
    scene, camera, _ = array_scene()
    outputs = ("color", "depth", "object_ids", "normals")
    for renderer in [compute, cpu]:
        a = renderer.render(renderer.upload(from_file), from_file.camera, outputs=outputs)
        b = renderer.render(renderer.upload(scene), camera, outputs=outputs)
        assert (a["object_ids"] > 0).sum() > 1000
        for name in outputs:
            assert np.array_equal(a[name], b[name]), (renderer.backend, name)


SHAPES = {
    "color": ((72, 96, 3), np.uint8),
    "color_linear": ((72, 96, 3), np.float32),
    "depth": ((72, 96), np.float32),
    "ray_distance": ((72, 96), np.float32),
    "object_ids": ((72, 96), np.uint32),
    "material_ids": ((72, 96), np.uint32),
    "normals": ((72, 96, 3), np.float32),
    "mask": ((72, 96), np.bool_),
    "albedo": ((72, 96, 3), np.float32),
    "uv": ((72, 96, 2), np.float32),
}


def test_every_output_has_its_shape_and_dtype(compute, cpu):
    assert set(SHAPES) == set(tilelight.OUTPUTS)
    scene, camera, object_id = array_scene()
    for renderer in [compute, cpu]:
        frame = renderer.render(renderer.upload(scene), camera, outputs=tuple(SHAPES))
        for name, (shape, dtype) in SHAPES.items():
            assert frame[name].shape == shape and frame[name].dtype == dtype, (renderer.backend, name)
        hit = frame["mask"]
        assert 1000 < hit.sum() < hit.size
        assert np.all(frame["object_ids"][hit] == object_id) and np.all(frame["object_ids"][~hit] == 0)
        assert np.all(np.isinf(frame["depth"][~hit])) and np.all(np.isfinite(frame["depth"][hit]))
        # Distance along the ray is at least the depth along the axis.
        assert np.all(frame["ray_distance"][hit] >= frame["depth"][hit] * (1 - 1e-6))
        lengths = np.linalg.norm(frame["normals"][hit], axis=-1)
        assert np.all(np.abs(lengths - 1) < 1e-5), "unit normals"
        assert np.all(frame["normals"][~hit] == 0)
        assert np.allclose(frame["albedo"][hit], (0.7, 0.3, 0.2))


def test_out_arrays_are_written_in_place(compute):
    scene, camera, _ = array_scene()
    gpu_scene = compute.upload(scene)
    outputs = ("color", "depth", "object_ids")
    out = {name: np.zeros(SHAPES[name][0], SHAPES[name][1]) for name in outputs}
    frame = compute.render(gpu_scene, camera, outputs=outputs, out=out)
    fresh = compute.render(gpu_scene, camera, outputs=outputs)
    for name in outputs:
        assert frame[name] is out[name], name
        assert np.array_equal(out[name], fresh[name]), name
    with pytest.raises(tilelight.UsageError, match="shape"):
        compute.render(gpu_scene, camera, outputs=("depth",), out={"depth": np.zeros((72, 95), np.float32)})
    with pytest.raises(tilelight.UsageError, match="float32"):
        compute.render(gpu_scene, camera, outputs=("depth",), out={"depth": np.zeros((72, 96), np.float64)})
    with pytest.raises(tilelight.UsageError, match="not an output"):
        compute.render(gpu_scene, camera, outputs=("depth",), out={"color": out["color"]})


def resident_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def test_ten_thousand_frames_keep_memory_flat(compute):
    scene, camera, object_id = array_scene()
    gpu_scene = compute.upload(scene)
    outputs = ("color", "depth", "object_ids")
    for _ in range(200):  # warm: the targets, the allocator's pools
        frame = compute.render(gpu_scene, camera, 64, 48, outputs=outputs)
    warm = resident_bytes()
    for k in range(10_000):
        frame = compute.render(gpu_scene, camera, 64, 48, outputs=outputs)
    grown = resident_bytes() / warm
    assert grown < 1.05, f"resident memory grew by {100 * (grown - 1):.1f} % over 10 000 frames"
    fresh = tilelight.Renderer("compute", validation=True)
    expected = fresh.render(fresh.upload(scene), camera, 64, 48, outputs=outputs)
    for name in outputs:
        assert np.array_equal(frame[name], expected[name]), name


def test_moving_an_object_renders_as_building_it_there(compute, cpu):
    scene, camera, object_id = array_scene()
    moved = np.array([[0.8, 0, 0, -0.3], [0, 0.8, 0, 0.2], [0, 0, 0.8, 0.1], [0, 0, 0, 1]], dtype=np.float32)
    for renderer in [compute, cpu]:
        gpu_scene = renderer.upload(scene)
        before = renderer.render(gpu_scene, camera)["color"]
        gpu_scene.set_transform(object_id, moved)
        after = renderer.render(gpu_scene, camera)["color"]
        there, _, _ = array_scene()
        there.set_transform(object_id, moved)
        expected = renderer.render(renderer.upload(there), camera)["color"]
        assert not np.array_equal(before, after)
        assert np.array_equal(after, expected), renderer.backend
    with pytest.raises(tilelight.UsageError, match="object id 7"):
        compute.upload(scene).set_transform(7, moved)


def test_bad_scenes_and_arrays_raise_with_what_is_wrong(tmp_path, compute):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[light]]\ntype = "spot"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\ncutoff = 270\n')
    with pytest.raises(tilelight.SceneError, match=r"bad.toml:5: .*cutoff"):
        tilelight.load_scene(bad)
    with pytest.raises(tilelight.SceneError, match="no such file|cannot read"):
        tilelight.load_scene(tmp_path / "missing.obj")
    vertices, faces, _ = uv_sphere(8, 4)
    scene = tilelight.Scene()
    cases = [
        (dict(vertices=vertices[:, :2], faces=faces), r"vertices: shape \[\d+, 2\]; allowed: \(N, 3\)"),
        (dict(vertices=vertices.astype(np.float64), faces=faces), "not a float32 numpy array"),
        (dict(vertices=np.where(np.arange(len(vertices))[:, None] == 3, np.nan, vertices).astype(np.float32), faces=faces), "vertices: row 3 has NaN"),
        (dict(vertices=vertices, faces=faces + 1), r"faces: face \d+ refers to vertex %d; allowed: 0 to %d" % (len(vertices), len(vertices) - 1)),
        (dict(vertices=vertices, faces=-faces), "refers to vertex -"),
        (dict(vertices=vertices, faces=faces.astype(np.float32)), "not an int32 or int64"),
        (dict(vertices=vertices, faces=faces[:, :2]), r"faces: shape"),
        (dict(vertices=vertices, faces=faces, normals=vertices[:3]), "normals: 3 rows for"),
        (dict(vertices=vertices, faces=faces, transform=np.eye(3)), r"transform: not a \(4, 4\)"),
        (dict(vertices=vertices, faces=faces, material=tilelight.Material(diffuse=(-1, 0, 0))), "negative"),
        (dict(vertices=vertices, faces=faces, material=tilelight.Material(texture=np.zeros((4, 4, 3), np.uint8))), "no uvs"),
    ]
    for kwargs, message in cases:
        with pytest.raises(tilelight.SceneError, match=message):
            scene.add_mesh(**kwargs)
    assert scene.object_count == 0, "a failed add_mesh leaves the scene as it was"
    assert issubclass(tilelight.SceneError, ValueError) and issubclass(tilelight.SceneError, tilelight.TilelightError)
    with pytest.raises(tilelight.SceneError, match="cutoff"):
        tilelight.spot_light((0, 1, 0), (0, -1, 0), cutoff=200)
    with pytest.raises(tilelight.UsageError, match="fov_y"):
        tilelight.Camera.look_at((0, 0, 5), fov_y=0)
    with pytest.raises(tilelight.UsageError, match="target must differ"):
        tilelight.Camera.look_at((0, 0, 0))
    with pytest.raises(tilelight.UsageError, match="not a rigid motion"):
        tilelight.Camera.from_intrinsics(np.eye(3), np.diag([2.0, 2.0, 2.0, 1.0]))
    scene_ok, camera, _ = array_scene()
    gpu_scene = compute.upload(scene_ok)
    with pytest.raises(tilelight.UsageError, match='output "colour"; allowed: color'):
        compute.render(gpu_scene, camera, outputs=("colour",))
    with pytest.raises(tilelight.UsageError, match="1 to 4"):
        compute.render(gpu_scene, camera, ssaa=5)
    with pytest.raises(tilelight.UsageError, match="uploaded by another renderer"):
        tilelight.Renderer("cpu").render(gpu_scene, camera)


def test_a_missing_device_is_a_device_error():
    with pytest.raises(tilelight.DeviceError, match="no-such-gpu"):
        tilelight.Renderer("compute", device="no-such-gpu")
    assert any(d["picked"] for d in tilelight.devices())
    with pytest.raises(tilelight.UsageError, match='backend "vulkan"'):
        tilelight.Renderer("vulkan")


def test_a_vulkan_loader_that_is_missing_is_a_device_error(tmp_path):
    """A process whose loader finds no driver: the error says what to install."""
    env = dict(os.environ, VK_ICD_FILENAMES=str(tmp_path / "none.json"), VK_DRIVER_FILES=str(tmp_path / "none.json"))
    code = "import tilelight\ntry:\n    tilelight.Renderer()\nexcept tilelight.DeviceError as e:\n    print('DeviceError', e)\n"
    result = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert result.stdout.startswith("DeviceError"), result.stdout + result.stderr
    assert "cpu" in result.stdout


def test_intrinsics_and_poses_render_as_the_cli_s_camera(tmp_path, compute):
    """Camera.from_intrinsics with an OpenCV pose is the scene file's camera of the same K
    and matrix: the same bytes."""
    scene = tilelight.load_scene(ROOT / "examples" / "calibrated-camera.toml")
    w2c = np.array(
        [
            [0.857493, 0.000000, -0.514496, 0.000000],
            [0.166924, -0.945905, 0.278207, 0.000000],
            [-0.486664, -0.324443, -0.811107, 6.164414],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )
    K = np.array([[615.2, 0, 322.4], [0, 614.8, 241.1], [0, 0, 1]])
    camera = tilelight.Camera.from_intrinsics(K, w2c, convention="opencv", world_to_camera=True, near=0.1, far=50.0)
    gpu_scene = compute.upload(scene)
    a = compute.render(gpu_scene, scene.camera)["color"]
    b = compute.render(gpu_scene, camera, 640, 480)["color"]
    assert np.array_equal(a, b)
    assert np.allclose(camera.intrinsics(640, 480), K)
    # The same camera in OpenGL's axes.
    c2w_gl = camera.camera_to_world("opengl")
    again = tilelight.Camera.from_intrinsics(K, c2w_gl, convention="opengl", near=0.1, far=50.0)
    assert np.array_equal(compute.render(gpu_scene, again, 640, 480)["color"], a)


def test_render_many_and_two_threads_give_the_frames_of_one(compute):
    scene, _, object_id = array_scene()
    gpu_scene = compute.upload(scene)
    cameras = [tilelight.Camera.look_at((3.5 * np.sin(a), 1.0, 3.5 * np.cos(a))) for a in np.linspace(0, 6, 8)]
    one = [compute.render(gpu_scene, c, 80, 60)["color"] for c in cameras]
    many = list(compute.render_many(gpu_scene, cameras, 80, 60))
    assert all(np.array_equal(a, b["color"]) for a, b in zip(one, many))
    # Frames begun ahead by two iterators at once, and render() between, on one renderer.
    outputs = ("color", "depth", "object_ids")
    a = compute.render_many(gpu_scene, cameras, 80, 60, outputs=outputs)
    b = compute.render_many(gpu_scene, cameras[::-1], 80, 60, outputs=outputs)
    for i in range(len(cameras)):
        fa, fb = next(a), next(b)
        mid = compute.render(gpu_scene, cameras[i], 80, 60)["color"]
        assert np.array_equal(fa["color"], one[i]) and np.array_equal(mid, one[i])
        assert np.array_equal(fb["color"], one[-1 - i])
        assert fa["depth"].shape == (60, 80) and fa["object_ids"].dtype == np.uint32
    assert next(a, None) is None and len(b) == 0
    # More iterators alive at once than a renderer holds frames begun: the later ones do
    # not look ahead, and every frame is still its camera's; render() between them works.
    many = [compute.render_many(gpu_scene, cameras, 80, 60) for _ in range(6)]
    for i in range(len(cameras)):
        for it in many:
            assert np.array_equal(next(it)["color"], one[i])
        assert np.array_equal(compute.render(gpu_scene, cameras[i], 80, 60)["color"], one[i])
    del many
    # While an iterator has its next frame begun, the scene's objects cannot move; once it
    # is used up, or deleted half way, they can.
    # (Moved to where it is.)
    where = np.eye(4)
    where[:3, 3] = (0.25, 0.0, -0.5)
    moving = compute.render_many(gpu_scene, cameras, 80, 60)
    next(moving)
    with pytest.raises(tilelight.UsageError, match="render_many iterator of this scene"):
        gpu_scene.set_transform(object_id, where)
    del moving
    gpu_scene.set_transform(object_id, where)
    for _ in compute.render_many(gpu_scene, cameras[:2], 80, 60):
        pass
    gpu_scene.set_transform(object_id, where)
    # Two threads on one renderer take turns; two threads with a renderer each run at once.
    other = tilelight.Renderer("compute", validation=True)
    other_scene = other.upload(scene)
    results = {}
    errors = []

    def work(name, renderer, gpu):
        try:
            for k in range(3):
                for i, c in enumerate(cameras):
                    results[(name, k, i)] = renderer.render(gpu, c, 80, 60)["color"]
        except Exception as e:  # reported below
            errors.append(e)

    threads = [
        threading.Thread(target=work, args=("shared-a", compute, gpu_scene)),
        threading.Thread(target=work, args=("shared-b", compute, gpu_scene)),
        threading.Thread(target=work, args=("own", other, other_scene)),
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert len(results) == 3 * 3 * len(cameras)
    for (name, k, i), image in results.items():
        assert np.array_equal(image, one[i]), (name, k, i)


def test_a_camera_file_from_the_cli_renders_the_cli_s_images(tmp_path, compute):
    """`render --turntable --write-cameras transforms.json` then `read_cameras`: each view
    renders from Python as the command line rendered it."""
    scene_path = ROOT / "examples" / "calibrated-camera.toml"
    cams = tmp_path / "transforms.json"
    subprocess.run(
        [str(cli()), "render", str(scene_path), "-o", str(tmp_path / "{name}.png"), "--width", "80", "--height", "60",
         "--turntable", "3", "--write-cameras", str(cams)],
        check=True,
    )
    scene = tilelight.load_scene(scene_path)
    views = tilelight.read_cameras(cams, near=scene.camera.near, far=scene.camera.far)
    assert [v["name"] for v in views] == ["camera", "turntable-0", "turntable-1", "turntable-2"]
    gpu_scene = compute.upload(scene)
    for v in views:
        assert (v["width"], v["height"]) == (80, 60) and v["image"] == v["name"] + ".png"
        frame = compute.render(gpu_scene, v["camera"], v["width"], v["height"])
        assert np.array_equal(frame["color"], read_png(tmp_path / v["image"])), v["name"]
    bad = tmp_path / "bad.json"
    bad.write_text('{"camera_angle_x": 0.7, "frames": [{"file_path": "a.png"}]}')
    with pytest.raises(tilelight.SceneError, match=r"frames\[0\].transform_matrix: is missing"):
        tilelight.read_cameras(bad)
