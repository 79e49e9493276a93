//! Rendering: `Renderer` (one backend on one device, its targets and a reused frame),
//! `GpuScene` (a scene uploaded by one renderer), and the frame's outputs as numpy arrays,
//! new or written into the caller's (`out=`).
//!
//! Thread safety: a `Renderer` renders one frame at a time; calls from several threads
//! take turns on its lock, with the GIL released while the frame renders, so other Python
//! threads run meanwhile. Renderers of their own (one per thread) render at the same time.

use std::collections::HashMap;
use std::sync::Mutex;

use numpy::{Element, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tilelight::constants::NO_TRIANGLE;
use tilelight::planes;
use tilelight::scene::View;
use tilelight::{Backend, Frame, FrameOutputs, FrameTicket, RendererOptions};

use crate::camera::Camera;
use crate::errors;
use crate::scene::Scene;

/// Every output `Renderer.render` makes, in the order the docs list them.
pub const OUTPUT_NAMES: [&str; 10] =
    ["color", "color_linear", "depth", "ray_distance", "object_ids", "material_ids", "normals", "mask", "albedo", "uv"];

/// A renderer's state: the library's renderer and the frame it renders into, reused.
struct State {
    renderer: tilelight::Renderer,
    frame: Frame,
}

/// Renders frames of uploaded scenes with one backend: "compute" (tiled compute shaders,
/// the default), "pipeline" (Vulkan's graphics pipeline) or "cpu" (the reference
/// renderer, no Vulkan needed).
#[pyclass(module = "tilelight")]
pub struct Renderer {
    state: Mutex<State>,
    backend: Backend,
    validation: bool,
}

/// A scene uploaded by one renderer, for that renderer's frames. It keeps its renderer.
#[pyclass(module = "tilelight")]
pub struct GpuScene {
    inner: Mutex<tilelight::GpuScene>,
    renderer: Py<Renderer>,
    /// Per triangle (scene order): its object id (1 + the object's index).
    object_of: Vec<u32>,
    /// Per triangle: its material id (1 + the material's index).
    material_of: Vec<u32>,
    objects: usize,
    /// The scene's image size: a frame's unless it says otherwise.
    size: (u32, u32),
    /// The scene itself, where moving an object means uploading it again (the compute
    /// backend's shadow maps are drawn at the upload).
    host: Option<tilelight::scene::Scene>,
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// What one frame is asked for.
struct Request {
    names: Vec<&'static str>,
    outputs: FrameOutputs,
}

fn request(outputs: Vec<String>, srgb: bool) -> PyResult<Request> {
    let mut names = Vec::new();
    for o in &outputs {
        let Some(&name) = OUTPUT_NAMES.iter().find(|n| **n == o.as_str()) else {
            return Err(errors::usage(format!("output \"{o}\"; allowed: {}", OUTPUT_NAMES.join(", "))));
        };
        if names.contains(&name) {
            return Err(errors::usage(format!("output \"{o}\" is asked for twice")));
        }
        names.push(name);
    }
    let has = |n: &str| names.contains(&n);
    let surface = has("depth") || has("ray_distance") || has("normals");
    let mut fo = FrameOutputs { surface, srgb, ..FrameOutputs::default() };
    for (name, id) in [("color_linear", planes::HDR), ("albedo", planes::ALBEDO), ("uv", planes::UV)] {
        if has(name) {
            fo = fo.with(id);
        }
    }
    Ok(Request { names, outputs: fo })
}

/// An output's shape for a `w` × `h` frame.
fn shape(name: &str, w: usize, h: usize) -> Vec<usize> {
    match name {
        "color" | "color_linear" | "normals" | "albedo" => vec![h, w, 3],
        "uv" => vec![h, w, 2],
        _ => vec![h, w],
    }
}

/// The array to write output `name` into: the caller's from `out` (checked: its dtype,
/// shape, C order and writeable), else a new one.
fn target<'py, T: Element>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyDict>>,
    name: &str,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let given = match out {
        Some(d) => d.get_item(name)?,
        None => None,
    };
    let Some(given) = given else {
        return Ok(unsafe { PyArrayDyn::<T>::new(py, shape.to_vec(), false) });
    };
    let dtype = numpy::dtype::<T>(py);
    let array = given.cast_into::<PyArrayDyn<T>>().map_err(|_| {
        errors::usage(format!(
            "out[\"{name}\"]: not a numpy array of {dtype}; allowed: a C-contiguous {dtype} array of shape {shape:?}"
        ))
    })?;
    if array.shape() != shape {
        return Err(errors::usage(format!("out[\"{name}\"]: shape {:?}; this frame's is {shape:?}", array.shape())));
    }
    if !array.is_c_contiguous() {
        return Err(errors::usage(format!("out[\"{name}\"]: not C-contiguous")));
    }
    Ok(array)
}

/// A target array of `name` ([`target`]), filled by `write` from the frame.
fn fill<'py, T: Element + Copy>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyDict>>,
    name: &str,
    shape: &[usize],
    write: impl FnOnce(&mut [T]),
) -> PyResult<Bound<'py, PyAny>> {
    let array = target::<T>(py, out, name, shape)?;
    {
        let mut rw =
            array.try_readwrite().map_err(|_| errors::usage(format!("out[\"{name}\"]: not writeable, or in use")))?;
        let slice = rw.as_slice_mut().map_err(|_| errors::usage(format!("out[\"{name}\"]: not contiguous")))?;
        write(slice);
    }
    Ok(array.into_any())
}

/// `src` into `dst`, of the same length ([`GpuScene::arrays`] checked it).
fn copy<T: Copy>(dst: &mut [T], src: &[T]) {
    dst.copy_from_slice(src);
}

/// Distances with the background's 0 as infinity.
fn infinite(dst: &mut [f32], src: &[f32]) {
    for (d, &s) in dst.iter_mut().zip(src) {
        *d = if s > 0.0 { s } else { f32::INFINITY };
    }
}

impl GpuScene {
    /// The outputs of `frame`, rendered from this scene with `camera`, as arrays.
    fn arrays<'py>(
        &self,
        py: Python<'py>,
        frame: &Frame,
        camera: &tilelight::scene::Camera,
        names: &[&'static str],
        out: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if let Some(out) = out {
            for key in out.keys() {
                let key: String = key.extract()?;
                if !names.contains(&key.as_str()) {
                    return Err(errors::usage(format!(
                        "out[\"{key}\"]: not an output of this frame; it has {names:?}"
                    )));
                }
            }
        }
        let (w, h) = (frame.width as usize, frame.height as usize);
        let pixels = w * h;
        // What each output is made from has the output's size, or the frame lacks it.
        for &name in names {
            let (source, len, expected) = match name {
                "color" => ("color", frame.rgb.len(), 3 * pixels),
                "color_linear" => ("linear color plane", frame.plane(planes::HDR).len(), 3 * pixels),
                "albedo" => ("albedo plane", frame.plane(planes::ALBEDO).len(), 3 * pixels),
                "uv" => ("uv plane", frame.plane(planes::UV).len(), 2 * pixels),
                "depth" | "ray_distance" => ("eye depth", frame.eye_depth.len(), pixels),
                "normals" => ("normals", frame.normals.len(), 3 * pixels),
                _ => ("triangle ids", frame.triangle.len(), pixels),
            };
            if len != expected || frame.triangle.len() != pixels {
                let text = format!("the frame has {len} values of its {source}, not {expected}: {name} cannot be made");
                return Err(errors::raise(py, "TilelightError", text));
            }
        }
        let dict = PyDict::new(py);
        let triangles = &frame.triangle;
        let ids = |dst: &mut [u32], table: &[u32]| {
            for (d, &t) in dst.iter_mut().zip(triangles) {
                *d = if t == NO_TRIANGLE { 0 } else { table[t as usize] };
            }
        };
        for &name in names {
            let s = shape(name, w, h);
            let array = match name {
                "color" => fill(py, out, name, &s, |d: &mut [u8]| copy(d, &frame.rgb))?,
                "color_linear" => fill(py, out, name, &s, |d: &mut [f32]| copy(d, frame.plane(planes::HDR)))?,
                "albedo" => fill(py, out, name, &s, |d: &mut [f32]| copy(d, frame.plane(planes::ALBEDO)))?,
                "uv" => fill(py, out, name, &s, |d: &mut [f32]| copy(d, frame.plane(planes::UV)))?,
                "depth" => fill(py, out, name, &s, |d: &mut [f32]| infinite(d, &frame.eye_depth))?,
                "ray_distance" => fill(py, out, name, &s, |d: &mut [f32]| infinite(d, &frame.ray_distance(camera)))?,
                "object_ids" => fill(py, out, name, &s, |d: &mut [u32]| ids(d, &self.object_of))?,
                "material_ids" => fill(py, out, name, &s, |d: &mut [u32]| ids(d, &self.material_of))?,
                "mask" => fill(py, out, name, &s, |d: &mut [bool]| {
                    for (d, &t) in d.iter_mut().zip(triangles) {
                        *d = t != NO_TRIANGLE;
                    }
                })?,
                // 0, 0, 0 for the background already.
                "normals" => fill(py, out, name, &s, |d: &mut [f32]| copy(d, &frame.normals))?,
                _ => unreachable!("every name of OUTPUT_NAMES"),
            };
            dict.set_item(name, array)?;
        }
        Ok(dict)
    }
}

impl Renderer {
    /// Renders one frame of `scene` into the renderer's frame, the GIL released; then its
    /// outputs as arrays.
    #[allow(clippy::too_many_arguments)]
    fn frame<'py>(
        &self,
        py: Python<'py>,
        scene: &GpuScene,
        camera: &Camera,
        size: (u32, u32),
        request: &Request,
        ssaa: u32,
        out: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let view = View { camera: camera.at(size.0, size.1)?, width: size.0, height: size.1 };
        let state = &self.state;
        let gpu = &scene.inner;
        // The frame leaves the lock with its arrays, so that another thread's frame can
        // not write into it before it is read; it comes back after, for the next frame.
        let rendered = py.detach(|| -> tilelight::Result<(Frame, Vec<String>)> {
            let mut st = lock(state);
            st.ask(request, ssaa)?;
            let State { renderer, frame } = &mut *st;
            renderer.render_into(&lock(gpu), &view, frame)?;
            Ok((std::mem::take(frame), renderer.take_messages()))
        });
        let (frame, messages) = rendered.map_err(errors::from)?;
        self.arrays(py, scene, frame, messages, &view.camera, request, out)
    }

    /// The outputs of `frame`, which this renderer rendered of `scene`, as arrays (an
    /// error where the validation layers reported something); the frame's own arrays go
    /// back to the renderer for its next frame.
    #[allow(clippy::too_many_arguments)]
    fn arrays<'py>(
        &self,
        py: Python<'py>,
        scene: &GpuScene,
        frame: Frame,
        messages: Vec<String>,
        camera: &tilelight::scene::Camera,
        request: &Request,
        out: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        if self.validation && !messages.is_empty() {
            return Err(errors::raise(py, "DeviceError", format!("validation messages:\n{}", messages.join("\n"))));
        }
        let arrays = scene.arrays(py, &frame, camera, &request.names, out);
        let mut st = lock(&self.state);
        if st.frame.rgb.capacity() == 0 {
            st.frame = frame;
        }
        arrays
    }
}

impl State {
    /// The renderer set for a frame of `request` with `ssaa`.
    fn ask(&mut self, request: &Request, ssaa: u32) -> tilelight::Result<()> {
        if self.renderer.outputs() != request.outputs {
            self.renderer.set_outputs(request.outputs)?;
        }
        self.renderer.set_ssaa(ssaa)
    }
}

#[pymethods]
impl Renderer {
    /// A renderer of `backend` on `device` (an index as `devices()` lists them, or part
    /// of a name; None: the best there is), with the Khronos validation layers when
    /// `validation` (then any message they report raises `DeviceError`).
    #[new]
    #[pyo3(signature = (backend="compute", device=None, validation=false))]
    fn new(py: Python<'_>, backend: &str, device: Option<&Bound<'_, PyAny>>, validation: bool) -> PyResult<Renderer> {
        let backend: Backend = backend.parse().map_err(|_| {
            errors::usage(format!("backend \"{backend}\"; allowed: \"compute\", \"pipeline\", \"cpu\""))
        })?;
        let device = match device {
            None => None,
            Some(d) => Some(d.str()?.to_string().parse::<tilelight::vulkan::DeviceSelector>().expect("infallible")),
        };
        let options = RendererOptions { backend, validation, device };
        let renderer = py.detach(|| tilelight::Renderer::new(&options)).map_err(errors::from)?;
        Ok(Renderer { state: Mutex::new(State { renderer, frame: Frame::default() }), backend, validation })
    }

    /// "compute", "pipeline" or "cpu".
    #[getter]
    fn backend(&self) -> String {
        self.backend.to_string()
    }

    /// Puts `scene` on the device, once: its geometry, materials, textures and lights (and
    /// the shadow maps of lights that cast shadows). Its camera and size come with each
    /// frame.
    fn upload(slf: &Bound<'_, Renderer>, scene: &Scene) -> PyResult<GpuScene> {
        let py = slf.py();
        let this = slf.borrow();
        let state = &this.state;
        let inner = &scene.inner;
        let gpu = py.detach(|| lock(state).renderer.upload(inner)).map_err(errors::from)?;
        let object_of = inner.triangle_objects().into_iter().map(|o| o + 1).collect();
        let material_of = inner.triangle_materials().into_iter().map(|m| m + 1).collect();
        Ok(GpuScene {
            inner: Mutex::new(gpu),
            renderer: slf.clone().unbind(),
            object_of,
            material_of,
            objects: inner.objects.len(),
            size: (inner.width, inner.height),
            host: (this.backend == Backend::Compute && inner.lights.iter().any(|l| l.casts_shadows()))
                .then(|| inner.clone()),
        })
    }

    /// One frame of `scene` (uploaded by this renderer) seen by `camera`, `width` ×
    /// `height` pixels (default: the scene's size), as a dict of numpy arrays, one per
    /// name of `outputs`:
    ///
    /// - `color` (H, W, 3) uint8, linear values unless `srgb`;
    /// - `color_linear` (H, W, 3) float32, unclamped linear colour;
    /// - `depth` (H, W) float32, along the optical axis, inf where nothing is hit;
    /// - `ray_distance` (H, W) float32, from the eye along the pixel's ray, inf where
    ///   nothing is hit;
    /// - `object_ids`, `material_ids` (H, W) uint32, 0 for the background;
    /// - `normals` (H, W, 3) float32, world-space unit normals (within 1e-4 a component:
    ///   a 32-bit octahedral encoding), 0 for the background;
    /// - `mask` (H, W) bool; `albedo` (H, W, 3) float32; `uv` (H, W, 2) float32.
    ///
    /// `ssaa` samples a pixel along each axis (1 to 4). `out`: a dict of arrays to write
    /// into (the same dtype and shape), returned in place of new ones.
    #[pyo3(signature = (scene, camera, width=None, height=None, outputs=vec!["color".to_string()], ssaa=1, srgb=false, out=None))]
    #[allow(clippy::too_many_arguments)]
    fn render<'py>(
        &self,
        py: Python<'py>,
        scene: &GpuScene,
        camera: &Camera,
        width: Option<u32>,
        height: Option<u32>,
        outputs: Vec<String>,
        ssaa: u32,
        srgb: bool,
        out: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let request = request(outputs, srgb)?;
        let size = scene.size(py, width, height);
        self.frame(py, scene, camera, size, &request, ssaa, out)
    }

    /// The frames of `cameras`, in order, as an iterator of dicts (as `render` gives
    /// them). Each frame's readback overlaps the next one's rendering: when a frame is
    /// handed out the next one is already rendering on the device (on the cpu backend,
    /// which renders on the host, one after the other). The scene's objects cannot move
    /// while the iterator has a frame begun (`set_transform` raises `UsageError`).
    #[pyo3(signature = (scene, cameras, width=None, height=None, outputs=vec!["color".to_string()], ssaa=1, srgb=false))]
    #[allow(clippy::too_many_arguments)]
    fn render_many(
        slf: &Bound<'_, Renderer>,
        scene: &Bound<'_, GpuScene>,
        cameras: &Bound<'_, PyAny>,
        width: Option<u32>,
        height: Option<u32>,
        outputs: Vec<String>,
        ssaa: u32,
        srgb: bool,
    ) -> PyResult<Frames> {
        let request = request(outputs, srgb)?;
        let cameras = cameras
            .try_iter()?
            .map(|c| c.and_then(|c| c.extract::<PyRef<'_, Camera>>().map(|c| *c).map_err(Into::into)))
            .collect::<PyResult<Vec<Camera>>>()
            .map_err(|_| errors::usage("cameras: not an iterable of Camera"))?;
        let size = scene.borrow().size(slf.py(), width, height);
        let views = cameras
            .iter()
            .map(|c| Ok(View { camera: c.at(size.0, size.1)?, width: size.0, height: size.1 }))
            .collect::<PyResult<Vec<View>>>()?;
        Ok(Frames {
            renderer: slf.clone().unbind(),
            scene: scene.clone().unbind(),
            views,
            next: 0,
            ahead: None,
            request,
            ssaa,
        })
    }

    /// For measuring this package's overhead: `frames` frames rendered by the Rust API
    /// alone (`render_into` into one reused frame, no arrays made), each one's wall time
    /// in milliseconds, the GIL released.
    #[pyo3(signature = (scene, camera, width=None, height=None, outputs=vec!["color".to_string()], frames=10))]
    #[allow(clippy::too_many_arguments)]
    fn _rust_frame_times(
        &self,
        py: Python<'_>,
        scene: &GpuScene,
        camera: &Camera,
        width: Option<u32>,
        height: Option<u32>,
        outputs: Vec<String>,
        frames: usize,
    ) -> PyResult<Vec<f64>> {
        let request = request(outputs, false)?;
        let (w, h) = scene.size(py, width, height);
        let view = View { camera: camera.at(w, h)?, width: w, height: h };
        let state = &self.state;
        let gpu = &scene.inner;
        py.detach(|| -> tilelight::Result<Vec<f64>> {
            let mut st = lock(state);
            st.ask(&request, 1)?;
            let State { renderer, frame } = &mut *st;
            let scene = lock(gpu);
            let mut times = Vec::with_capacity(frames);
            for _ in 0..frames {
                let start = std::time::Instant::now();
                renderer.render_into(&scene, &view, frame)?;
                times.push(start.elapsed().as_secs_f64() * 1e3);
            }
            Ok(times)
        })
        .map_err(errors::from)
    }

    /// How long a frame may take on the device before it raises `DeviceError` (a hung
    /// device), in seconds.
    fn set_frame_timeout(&self, seconds: f64) -> PyResult<()> {
        if !(seconds > 0.0 && seconds.is_finite()) {
            return Err(errors::usage(format!("timeout {seconds}; allowed: a finite number of seconds > 0")));
        }
        lock(&self.state).renderer.set_frame_timeout(std::time::Duration::from_secs_f64(seconds));
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("Renderer(backend=\"{}\")", self.backend)
    }
}

impl GpuScene {
    /// A frame's size: the arguments, else the scene's.
    fn size(&self, _py: Python<'_>, width: Option<u32>, height: Option<u32>) -> (u32, u32) {
        (width.unwrap_or(self.size.0), height.unwrap_or(self.size.1))
    }
}

#[pymethods]
impl GpuScene {
    #[getter]
    fn triangle_count(&self) -> u64 {
        lock(&self.inner).triangle_count()
    }

    #[getter]
    fn object_count(&self) -> usize {
        self.objects
    }

    /// The renderer that uploaded it.
    #[getter]
    fn renderer(&self, py: Python<'_>) -> Py<Renderer> {
        self.renderer.clone_ref(py)
    }

    /// Moves object `object_id` (as `Scene.add_mesh` returned it) to `transform` (4, 4),
    /// object to world, for the next frames: its geometry stays on the device, only its
    /// transform is written. (On the compute backend, a scene whose lights cast shadows is
    /// uploaded again, since its shadow maps were drawn at the upload.)
    fn set_transform(&mut self, py: Python<'_>, object_id: u32, transform: &Bound<'_, PyAny>) -> PyResult<()> {
        let model = crate::scene::matrix4(transform, "transform")?;
        let count = self.objects;
        let index = (object_id as usize).checked_sub(1).filter(|&i| i < count).ok_or_else(|| {
            errors::usage(format!("object id {object_id}; allowed: 1 to {count} (the ids add_mesh returned)"))
        })?;
        let renderer = self.renderer.bind(py).borrow();
        let state = &renderer.state;
        let gpu = &self.inner;
        let begun = lock(state).renderer.frames_begun(&lock(gpu));
        if begun > 0 {
            return Err(errors::usage(
                "a render_many iterator of this scene has its next frame begun: objects move between frames of \
                 render(), or before render_many",
            ));
        }
        match &mut self.host {
            None => {
                py.detach(|| lock(state).renderer.set_transform(&mut lock(gpu), index, model)).map_err(errors::from)
            }
            Some(host) => {
                host.objects[index].model = model;
                let host = &*host;
                let fresh = py.detach(|| lock(state).renderer.upload(host)).map_err(errors::from)?;
                *lock(gpu) = fresh;
                Ok(())
            }
        }
    }

    /// What its shadows will get wrong whatever the view, one line each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        lock(&self.inner).warnings().to_vec()
    }
}

/// The frames of `Renderer.render_many`: each one begun on the device while the one
/// before it is read back and handed out.
#[pyclass(module = "tilelight")]
pub struct Frames {
    renderer: Py<Renderer>,
    scene: Py<GpuScene>,
    views: Vec<View>,
    /// The view of the next frame handed out.
    next: usize,
    /// That frame, begun (or what beginning it raised, raised when it is asked for).
    ahead: Option<tilelight::Result<FrameTicket>>,
    request: Request,
    ssaa: u32,
}

#[pymethods]
impl Frames {
    fn __iter__(slf: PyRef<'_, Self>) -> PyRef<'_, Self> {
        slf
    }

    fn __next__<'py>(&mut self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(&view) = self.views.get(self.next) else { return Ok(None) };
        self.next += 1;
        let renderer = self.renderer.bind(py).borrow();
        let scene = self.scene.bind(py).borrow();
        let following = self.views.get(self.next).copied();
        let (state, gpu) = (&renderer.state, &scene.inner);
        let (request, ssaa, ahead) = (&self.request, self.ssaa, &mut self.ahead);
        let rendered = py.detach(|| -> tilelight::Result<(Frame, Vec<String>)> {
            let mut st = lock(state);
            let gpu = lock(gpu);
            let this = match ahead.take() {
                Some(begun) => begun?,
                None => {
                    st.ask(request, ssaa)?;
                    st.renderer.begin_frame(&gpu, &view)?
                }
            };
            // The next frame renders on the device while this one is read back, turned
            // into arrays and used; where the renderer has room for it and one frame more
            // (other iterators' frames begun, and a `render` between), else not ahead.
            let room = st.renderer.frames_begun_in_all() + 2 <= tilelight::MAX_FRAMES_BEGUN;
            if let Some(following) = following.filter(|_| room) {
                *ahead = Some(st.ask(request, ssaa).and_then(|()| st.renderer.begin_frame(&gpu, &following)));
            }
            let State { renderer, frame } = &mut *st;
            renderer.finish_frame(&gpu, this, frame)?;
            Ok((std::mem::take(frame), renderer.take_messages()))
        });
        let (frame, messages) = rendered.map_err(errors::from)?;
        renderer.arrays(py, &scene, frame, messages, &view.camera, &self.request, None).map(Some)
    }

    fn __len__(&self) -> usize {
        self.views.len() - self.next
    }
}

impl Drop for Frames {
    /// A frame begun and never handed out is dropped with the iterator.
    fn drop(&mut self) {
        if let Some(Ok(ticket)) = self.ahead.take() {
            Python::attach(|py| {
                let renderer = self.renderer.bind(py).borrow();
                let state = &renderer.state;
                let _ = py.detach(|| lock(state).renderer.cancel_frame(ticket));
            });
        }
    }
}

/// The Vulkan devices, as `tilelight info` lists them: a dict each (index, name, kind,
/// driver, Vulkan version, vendor and device ids, why it cannot be used if it cannot,
/// and whether it is the one a renderer picks by default).
#[pyfunction]
pub fn devices(py: Python<'_>) -> PyResult<Vec<HashMap<&'static str, Py<PyAny>>>> {
    let (infos, picked) = py.detach(|| tilelight::vulkan::enumerate_devices(None)).map_err(errors::from)?;
    let picked = picked.ok();
    let mut list = Vec::new();
    for d in infos {
        let v = d.api_version;
        let mut m: HashMap<&'static str, Py<PyAny>> = HashMap::new();
        m.insert("index", d.index.into_pyobject(py)?.into_any().unbind());
        m.insert("name", d.name.clone().into_pyobject(py)?.into_any().unbind());
        m.insert("kind", d.kind_name().into_pyobject(py)?.into_any().unbind());
        m.insert("driver", d.driver.clone().into_pyobject(py)?.into_any().unbind());
        let version = format!("{}.{}.{}", v >> 22, (v >> 12) & 0x3ff, v & 0xfff);
        m.insert("vulkan", version.into_pyobject(py)?.into_any().unbind());
        m.insert("vendor_id", d.vendor_id.into_pyobject(py)?.into_any().unbind());
        m.insert("device_id", d.device_id.into_pyobject(py)?.into_any().unbind());
        m.insert("unusable", d.unusable.clone().into_pyobject(py)?.into_any().unbind());
        let is_picked = picked == Some(d.index);
        m.insert("picked", is_picked.into_pyobject(py)?.to_owned().into_any().unbind());
        list.push(m);
    }
    Ok(list)
}
