"""Types of tilelight's native module (``tilelight._native``); ``tilelight`` re-exports it all."""

from os import PathLike
from typing import Iterator, Literal, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

Triple = Tuple[float, float, float]
ArrayLike = npt.ArrayLike
OutputName = Literal[
    "color", "color_linear", "depth", "ray_distance", "object_ids", "material_ids", "normals", "mask", "albedo", "uv"
]

OUTPUTS: list[str]
"""Every output ``Renderer.render`` makes."""
SHADER_COMPILER: str
"""The compiler that made the embedded SPIR-V."""

class Camera:
    """A camera: a pose and a projection (docs/lighting-model.md, "Cameras")."""

    @staticmethod
    def look_at(
        eye: Triple,
        target: Triple = (0.0, 0.0, 0.0),
        up: Triple = (0.0, 1.0, 0.0),
        fov_y: float = 45.0,
        near: float = 0.1,
        far: float = 100.0,
    ) -> "Camera":
        """Looking from ``eye`` toward ``target``, ``up`` up in the image, over the vertical
        field of view ``fov_y`` degrees."""
    @staticmethod
    def orthographic(
        eye: Triple,
        target: Triple = (0.0, 0.0, 0.0),
        up: Triple = (0.0, 1.0, 0.0),
        height: float = 2.0,
        near: float = 0.1,
        far: float = 100.0,
    ) -> "Camera":
        """Parallel rays along the view from a window ``height`` world units tall (its width
        follows the image's aspect), centred on ``eye``."""
    @staticmethod
    def from_intrinsics(
        K: ArrayLike,
        pose: ArrayLike,
        convention: Literal["opencv", "opengl", "blender"] = "opencv",
        world_to_camera: bool = False,
        near: float = 0.1,
        far: float = 100.0,
        image_size: Optional[Tuple[int, int]] = None,
        orthographic: bool = False,
    ) -> "Camera":
        """An intrinsic matrix ``K`` (3, 3) in OpenCV's meaning (pixel (x, y)'s centre at
        u = x, v = y), in pixels of ``image_size`` (width, height) or, when None, of the
        rendered image; and a rigid (4, 4) ``pose``, camera to world (or world to camera
        with ``world_to_camera=True``) in ``convention``'s axes: "opencv" (x right, y down,
        looking along +z), "opengl" or "blender" (y up, looking along -z). With
        ``orthographic=True`` K is orthographic (fx, fy in pixels per world unit). A pose
        that is not a rigid motion raises ``UsageError``."""
    @property
    def eye(self) -> Triple: ...
    @property
    def axes(self) -> Tuple[Triple, Triple, Triple]:
        """Its unit axes in world space: (right, up, forward)."""
    @property
    def near(self) -> float: ...
    @property
    def far(self) -> float: ...
    @property
    def is_orthographic(self) -> bool: ...
    def intrinsics(self, width: int, height: int) -> npt.NDArray[np.float64]:
        """The K (3, 3) it renders a ``width`` x ``height`` image with, OpenCV's meaning."""
    def camera_to_world(self, convention: Literal["opencv", "opengl", "blender"] = "opencv") -> npt.NDArray[np.float64]:
        """Its camera-to-world matrix (4, 4) in ``convention``'s axes."""

def read_cameras(
    path: Union[str, PathLike], near: float = 0.1, far: float = 100.0, size: Tuple[int, int] = (640, 480)
) -> list[dict[str, object]]:
    """The views of a camera file (a NeRF ``transforms.json``, a JSON of views, a CSV), each
    a dict of ``name``, ``camera`` (a ``Camera``), ``width``, ``height`` and ``image`` (the
    path the file names, or None); ``near`` and ``far`` for every view, ``size`` where a
    transforms.json gives only angles. A lens distortion is a ``UserWarning``: the views
    are their undistorted pinhole cameras. Malformed files raise ``SceneError`` naming
    the frame and key."""

class Material:
    """A Phong material: linear RGB factors (docs/lighting-model.md)."""

    diffuse: Triple
    ambient: Triple
    specular: Triple
    shininess: float
    emission: Triple
    texture: Optional[npt.NDArray[np.uint8]]
    def __init__(
        self,
        diffuse: Triple = (0.8, 0.8, 0.8),
        ambient: Optional[Triple] = None,
        specular: Triple = (0.0, 0.0, 0.0),
        shininess: float = 0.0,
        emission: Triple = (0.0, 0.0, 0.0),
        texture: Optional[npt.NDArray[np.uint8]] = None,
    ) -> None:
        """``ambient`` defaults to ``diffuse``. ``texture``: the diffuse map, (H, W, 3) or
        (H, W, 4) uint8 sRGB-encoded texels (decoded to linear, mipmapped, sampled
        trilinearly), multiplying k_d and k_a; the mesh needs ``uvs``."""

class Light:
    """A light; make one with ``point_light``, ``spot_light``, ``directional_light`` or
    ``ambient_light``."""

def point_light(
    position: Triple,
    diffuse: Triple = (1.0, 1.0, 1.0),
    specular: Optional[Triple] = None,
    ambient: Triple = (0.0, 0.0, 0.0),
    range: Optional[float] = None,
    shadows: bool = False,
) -> Light:
    """A point light: ``diffuse`` and ``specular`` (default: ``diffuse``) fall off with 1/d²;
    beyond ``range`` it gives nothing; ``shadows`` from shadow maps."""

def spot_light(
    position: Triple,
    direction: Triple,
    cutoff: float = 30.0,
    exponent: float = 0.0,
    inner_cutoff: Optional[float] = None,
    diffuse: Triple = (1.0, 1.0, 1.0),
    specular: Optional[Triple] = None,
    ambient: Triple = (0.0, 0.0, 0.0),
    range: Optional[float] = None,
    shadows: bool = False,
) -> Light:
    """A spot light shining along ``direction``: a cone of half-angle ``cutoff`` degrees
    with the lecture's ``exponent``, or the smooth cone from ``inner_cutoff``."""

def directional_light(
    direction: Triple,
    diffuse: Triple = (1.0, 1.0, 1.0),
    specular: Optional[Triple] = None,
    ambient: Triple = (0.0, 0.0, 0.0),
    shadows: bool = False,
) -> Light:
    """Light travelling along ``direction``, of constant intensity."""

def ambient_light(ambient: Triple = (0.2, 0.2, 0.2)) -> Light:
    """Ambient light reaching every point alike."""

class Scene:
    """Meshes with materials and transforms, lights, a camera and an image size."""

    def __init__(self, width: int = 640, height: int = 480, background: Triple = (0.0, 0.0, 0.0)) -> None: ...
    def add_mesh(
        self,
        vertices: npt.NDArray[np.float32],
        faces: Union[npt.NDArray[np.int32], npt.NDArray[np.int64]],
        normals: Optional[npt.NDArray[np.float32]] = None,
        uvs: Optional[npt.NDArray[np.float32]] = None,
        colors: Optional[npt.NDArray[np.float32]] = None,
        material: Optional[Material] = None,
        transform: Optional[ArrayLike] = None,
        cull_back_faces: bool = False,
    ) -> int:
        """Adds a mesh and returns its object id (1 for the first: the value ``object_ids``
        holds where it is seen). ``vertices`` (N, 3) float32; ``faces`` (M, 3) int32 or
        int64, counter-clockwise seen from the front; ``normals`` (N, 3) float32, else smooth
        area-weighted ones; ``uvs`` (N, 2) float32, (0, 0) the texture's top-left corner;
        ``colors`` (N, 3) or (N, 4) float32 linear, multiplying k_d and k_a; ``transform``
        (4, 4) object to world. Wrong shapes, dtypes, NaN and out-of-range indices raise
        ``SceneError`` and leave the scene as it was."""
    def add_light(self, light: Light) -> None: ...
    def set_transform(self, object_id: int, transform: ArrayLike) -> None:
        """Moves an object of this (host) scene; an uploaded one moves with
        ``GpuScene.set_transform``."""
    camera: Camera
    """The scene's own camera (a scene file's first)."""
    @property
    def cameras(self) -> list[Tuple[str, Camera]]:
        """A scene file's named cameras, in order."""
    @property
    def size(self) -> Tuple[int, int]:
        """The image size the scene gives (width, height)."""
    @property
    def object_count(self) -> int: ...
    @property
    def triangle_count(self) -> int: ...
    @property
    def light_count(self) -> int: ...
    @property
    def warnings(self) -> list[str]:
        """What loading tolerated (a missing texture, say), one line each."""

def suite_scene(name: str) -> Scene:
    """A procedural scene of ``tilelight bench --suite standard`` by name ("medium",
    "textured", "lecture", ...), with its camera and size: for measuring."""

def load_scene(path: Union[str, PathLike]) -> Scene:
    """A scene file (.toml) or model file (.obj, .gltf, .glb, .ply, .stl), as ``tilelight
    render`` reads it; raises ``SceneError`` naming the file, line or field."""

class GpuScene:
    """A scene uploaded by one renderer, for that renderer's frames; it keeps the renderer."""

    @property
    def triangle_count(self) -> int: ...
    @property
    def object_count(self) -> int: ...
    @property
    def renderer(self) -> "Renderer": ...
    @property
    def warnings(self) -> list[str]: ...
    def set_transform(self, object_id: int, transform: ArrayLike) -> None:
        """Moves object ``object_id`` to ``transform`` (4, 4) for the next frames, without
        uploading its geometry again (on the compute backend a scene whose lights cast
        shadows is uploaded again: its shadow maps depend on where the objects are).
        ``UsageError`` while a ``render_many`` iterator of the scene has a frame begun."""

class Frames(Iterator[dict[str, np.ndarray]]):
    """The frames of ``Renderer.render_many``: when one is handed out, the next one is
    already rendering on the device. Deleting the iterator drops the frame it has begun."""

    def __next__(self) -> dict[str, np.ndarray]: ...
    def __len__(self) -> int: ...

class Renderer:
    """One backend on one device: "compute" (tiled compute shaders), "pipeline" (Vulkan's
    graphics pipeline) or "cpu" (the reference renderer, no Vulkan needed). Thread-safe:
    frames from several threads take turns, the GIL released while each renders."""

    def __init__(
        self,
        backend: Literal["compute", "pipeline", "cpu"] = "compute",
        device: Union[int, str, None] = None,
        validation: bool = False,
    ) -> None:
        """``device``: an index as ``devices()`` lists them, or part of a name; None picks
        the best. ``validation``: the Khronos validation layers, any message raising
        ``DeviceError``. No device raises ``DeviceError`` saying what to install."""
    @property
    def backend(self) -> str: ...
    def upload(self, scene: Scene) -> GpuScene:
        """Puts the scene on the device once (geometry, materials, textures, lights, shadow
        maps)."""
    def render(
        self,
        scene: GpuScene,
        camera: Camera,
        width: Optional[int] = None,
        height: Optional[int] = None,
        outputs: Sequence[OutputName] = ("color",),
        ssaa: int = 1,
        srgb: bool = False,
        out: Optional[Mapping[str, np.ndarray]] = None,
    ) -> dict[str, np.ndarray]:
        """One frame (default size: the scene's), a dict with one array per output:

        - ``color`` (H, W, 3) uint8: linear values, or sRGB-encoded with ``srgb=True``;
        - ``color_linear`` (H, W, 3) float32: the unclamped linear colour (compute, cpu);
        - ``depth`` (H, W) float32: along the optical axis, ``inf`` where nothing is hit;
        - ``ray_distance`` (H, W) float32: from the eye along the pixel's ray, ``inf``
          where nothing is hit;
        - ``object_ids`` (H, W) uint32: the ids ``add_mesh`` returned, 0 for the
          background; ``material_ids`` (H, W) uint32: 1 + the material's index, 0 for the
          background;
        - ``normals`` (H, W, 3) float32: world-space unit shading normals, through a
          32-bit octahedral encoding (within 1e-4 a component), 0 for the background;
        - ``mask`` (H, W) bool; ``albedo`` (H, W, 3) float32 (compute, cpu); ``uv`` (H, W, 2)
          float32 (compute, cpu).

        ``ssaa``: samples a pixel along each axis, 1 to 4 (compute, cpu). ``out``: arrays to
        write into, by output name (C-contiguous, the output's dtype and shape); the
        returned dict holds them."""
    def render_many(
        self,
        scene: GpuScene,
        cameras: Sequence[Camera],
        width: Optional[int] = None,
        height: Optional[int] = None,
        outputs: Sequence[OutputName] = ("color",),
        ssaa: int = 1,
        srgb: bool = False,
    ) -> Frames:
        """The frames of ``cameras`` in order. Each frame's readback (the copies out of
        mapped memory, the arrays, and what the caller does with them) overlaps the next
        frame's rendering on the device; on the cpu backend they render one after the
        other. A renderer holds a few frames begun at a time: with several iterators of
        one renderer alive, the later ones render without looking ahead. While the
        iterator has a frame begun, ``GpuScene.set_transform`` of the scene raises
        ``UsageError``."""
    def set_frame_timeout(self, seconds: float) -> None:
        """How long a frame may take on the device before it raises ``DeviceError``."""

def devices() -> list[dict[str, object]]:
    """The Vulkan devices as ``tilelight info`` lists them: index, name, kind, driver,
    vulkan, vendor_id, device_id, unusable (why not, or None), picked."""
