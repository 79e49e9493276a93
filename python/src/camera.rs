//! Cameras as the scene format defines them (docs/lighting-model.md, "Cameras"): look-at
//! with a field of view, orthographic, or an intrinsic matrix K in OpenCV's meaning with
//! a pose matrix in a named convention.

use glam::Vec3;
use pyo3::prelude::*;
use tilelight::scene::{self as ts, Convention, Intrinsics, Projection};

use crate::errors;

/// A camera: a pose and a projection. Make one with `Camera.look_at`,
/// `Camera.orthographic` or `Camera.from_intrinsics`.
#[pyclass(module = "tilelight", frozen)]
#[derive(Clone, Copy)]
pub struct Camera {
    inner: ts::Camera,
    /// K is in pixels of whatever size is rendered (no `image_size` was given).
    k_at_render_size: bool,
}

/// An RGB triple or a point, as Python passes it.
type Triple = (f32, f32, f32);

fn vec3(name: &str, v: (f32, f32, f32)) -> PyResult<Vec3> {
    let v = Vec3::new(v.0, v.1, v.2);
    match v.is_finite() {
        true => Ok(v),
        false => Err(errors::usage(format!("{name} {v} is not finite"))),
    }
}

impl Camera {
    pub fn of(inner: ts::Camera) -> Camera {
        Camera { inner, k_at_render_size: false }
    }

    /// The camera for a `width` × `height` image: a K given without its image size is
    /// that size's.
    pub fn at(&self, width: u32, height: u32) -> PyResult<ts::Camera> {
        let mut c = self.inner;
        if self.k_at_render_size {
            c.projection = match c.projection {
                Projection::Intrinsics(k) => Projection::Intrinsics(Intrinsics { width, height, ..k }),
                Projection::OrthographicIntrinsics(k) => {
                    Projection::OrthographicIntrinsics(Intrinsics { width, height, ..k })
                }
                p => p,
            };
        }
        Ok(c)
    }

    /// Checked as a view of one pixel: what a camera alone can get wrong.
    fn checked(self) -> PyResult<Camera> {
        let view = ts::View { camera: self.at(1, 1)?, width: 1, height: 1 };
        view.check().map_err(errors::from)?;
        Ok(self)
    }
}

fn planes(near: f32, far: f32) -> PyResult<()> {
    if !(near > 0.0 && near.is_finite() && far > near && far.is_finite()) {
        return Err(errors::usage(format!("near {near} and far {far}; allowed: 0 < near < far, both finite")));
    }
    Ok(())
}

#[pymethods]
impl Camera {
    /// Looking from `eye` toward `target` with `up` up in the image, over the vertical
    /// field of view `fov_y` degrees.
    #[staticmethod]
    #[pyo3(signature = (eye, target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0), fov_y=45.0, near=0.1, far=100.0))]
    fn look_at(
        eye: (f32, f32, f32),
        target: (f32, f32, f32),
        up: (f32, f32, f32),
        fov_y: f32,
        near: f32,
        far: f32,
    ) -> PyResult<Camera> {
        planes(near, far)?;
        if !(fov_y > 0.0 && fov_y < 180.0) {
            return Err(errors::usage(format!("fov_y {fov_y}; allowed: 0 < fov_y < 180 degrees")));
        }
        let inner = ts::Camera {
            eye: vec3("eye", eye)?,
            target: vec3("target", target)?,
            up: vec3("up", up)?,
            fov_y_deg: fov_y,
            near,
            far,
            ..ts::Camera::default()
        };
        Camera::of(inner).checked()
    }

    /// Parallel rays along the view from a window `height` world units tall (its width
    /// follows the image's aspect), centred on `eye`.
    #[staticmethod]
    #[pyo3(signature = (eye, target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0), height=2.0, near=0.1, far=100.0))]
    fn orthographic(
        eye: (f32, f32, f32),
        target: (f32, f32, f32),
        up: (f32, f32, f32),
        height: f32,
        near: f32,
        far: f32,
    ) -> PyResult<Camera> {
        planes(near, far)?;
        if !(height > 0.0 && height.is_finite()) {
            return Err(errors::usage(format!("height {height}; allowed: a finite height > 0")));
        }
        let inner = ts::Camera {
            eye: vec3("eye", eye)?,
            target: vec3("target", target)?,
            up: vec3("up", up)?,
            near,
            far,
            projection: Projection::Orthographic { height },
            ..ts::Camera::default()
        };
        Camera::of(inner).checked()
    }

    /// An intrinsic matrix `K` (3, 3) in OpenCV's meaning (pixel (x, y)'s centre at
    /// u = x, v = y), in pixels of `image_size` (width, height), or of the rendered image
    /// when None; and a (4, 4) `pose`, `camera_to_world` (or, with
    /// `world_to_camera=True`, the inverse) in `convention`'s axes: "opencv" (y down, +z
    /// forward), "opengl" or "blender" (y up, −z forward). `orthographic=True`: K is an
    /// orthographic K, fx and fy in pixels per world unit.
    #[staticmethod]
    #[pyo3(signature = (K, pose, convention="opencv", world_to_camera=false, near=0.1, far=100.0, image_size=None, orthographic=false))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn from_intrinsics(
        K: &Bound<'_, PyAny>,
        pose: &Bound<'_, PyAny>,
        convention: &str,
        world_to_camera: bool,
        near: f32,
        far: f32,
        image_size: Option<(u32, u32)>,
        orthographic: bool,
    ) -> PyResult<Camera> {
        planes(near, far)?;
        let k: Vec<Vec<f64>> = K
            .call_method0("tolist")
            .and_then(|l| l.extract())
            .or_else(|_| K.extract())
            .map_err(|_| errors::usage("K: not a (3, 3) array of numbers"))?;
        if k.len() != 3 || k.iter().any(|r| r.len() != 3) {
            return Err(errors::usage("K: not a (3, 3) array of numbers"));
        }
        if k[1][0] != 0.0 || k[2] != [0.0, 0.0, 1.0] {
            return Err(errors::usage("K: not an intrinsic matrix [[fx, skew, cx], [0, fy, cy], [0, 0, 1]]"));
        }
        let (width, height) = image_size.unwrap_or((1, 1));
        let intrinsics = Intrinsics {
            fx: k[0][0] as f32,
            fy: k[1][1] as f32,
            cx: k[0][2] as f32,
            cy: k[1][2] as f32,
            skew: k[0][1] as f32,
            width,
            height,
        };
        intrinsics.check().map_err(|e| errors::usage(format!("K: {e}")))?;
        let rows: Vec<Vec<f64>> = pose
            .call_method0("tolist")
            .and_then(|l| l.extract())
            .or_else(|_| pose.extract())
            .map_err(|_| errors::usage("pose: not a (4, 4) array of numbers"))?;
        if rows.len() != 4 || rows.iter().any(|r| r.len() != 4) {
            return Err(errors::usage("pose: not a (4, 4) array of numbers"));
        }
        let rows: [[f64; 4]; 4] = std::array::from_fn(|r| std::array::from_fn(|c| rows[r][c]));
        let allowed = Convention::NAMES.map(|n| format!("\"{n}\"")).join(", ");
        let convention = Convention::named(convention)
            .ok_or_else(|| errors::usage(format!("convention \"{convention}\"; allowed: {allowed}")))?;
        let (eye, orientation) =
            convention.pose(rows, !world_to_camera).map_err(|e| errors::usage(format!("pose: {e}")))?;
        let projection = match orthographic {
            true => Projection::OrthographicIntrinsics(intrinsics),
            false => Projection::Intrinsics(intrinsics),
        };
        let inner = ts::Camera { near, far, projection, ..ts::Camera::posed(eye, orientation) };
        Camera { inner, k_at_render_size: image_size.is_none() }.checked()
    }

    /// Where the camera is.
    #[getter]
    fn eye(&self) -> (f32, f32, f32) {
        self.inner.eye.into()
    }

    /// Its unit axes in world space: (right, up, forward).
    #[getter]
    fn axes(&self) -> (Triple, Triple, Triple) {
        let o = self.inner.orientation();
        (o.right.into(), o.up.into(), o.forward.into())
    }

    #[getter]
    fn near(&self) -> f32 {
        self.inner.near
    }

    #[getter]
    fn far(&self) -> f32 {
        self.inner.far
    }

    #[getter]
    fn is_orthographic(&self) -> bool {
        self.inner.is_orthographic()
    }

    /// The intrinsic matrix the camera renders a `width` × `height` image with, OpenCV's
    /// meaning (a field of view or window as its centred K).
    fn intrinsics<'py>(&self, py: Python<'py>, width: u32, height: u32) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let k = self.at(width, height)?.intrinsics(width, height);
        let rows = vec![
            vec![k.fx as f64, k.skew as f64, k.cx as f64],
            vec![0.0, k.fy as f64, k.cy as f64],
            vec![0.0, 0.0, 1.0],
        ];
        Ok(numpy::PyArray2::from_vec2(py, &rows).expect("3 rows of 3"))
    }

    /// Its camera-to-world matrix (4, 4) in `convention`'s axes.
    #[pyo3(signature = (convention="opencv"))]
    fn camera_to_world<'py>(&self, py: Python<'py>, convention: &str) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let convention = Convention::named(convention).ok_or_else(|| {
            errors::usage(format!("convention \"{convention}\"; allowed: \"opencv\", \"opengl\", \"blender\""))
        })?;
        let rows: Vec<Vec<f64>> =
            self.inner.camera_to_world(convention).iter().map(|r| r.iter().map(|&v| v as f64).collect()).collect();
        Ok(numpy::PyArray2::from_vec2(py, &rows).expect("4 rows of 4"))
    }

    fn __repr__(&self) -> String {
        let kind = match self.inner.projection {
            Projection::Perspective => format!("fov_y={}", self.inner.fov_y_deg),
            Projection::Orthographic { height } => format!("orthographic, height={height}"),
            Projection::Intrinsics(k) => format!("K fx={} fy={} cx={} cy={}", k.fx, k.fy, k.cx, k.cy),
            Projection::OrthographicIntrinsics(k) => {
                format!("orthographic K fx={} fy={} cx={} cy={}", k.fx, k.fy, k.cx, k.cy)
            }
        };
        format!("Camera(eye={:?}, {kind}, near={}, far={})", self.eye(), self.inner.near, self.inner.far)
    }
}

/// The views of a camera file (a NeRF `transforms.json`, a JSON of views, a CSV: README,
/// "Camera files"), each a dict of `name`, `camera`, `width`, `height` and `image` (the
/// path the file names, or None), with `near` and `far` for every view (no layout has
/// them). `size` is the image size where a transforms.json gives only angles. What the
/// file has that tilelight does not render (a lens distortion) is a Python warning.
#[pyfunction]
#[pyo3(signature = (path, near=0.1, far=100.0, size=(640, 480)))]
pub fn read_cameras(
    py: Python<'_>,
    path: std::path::PathBuf,
    near: f32,
    far: f32,
    size: (u32, u32),
) -> PyResult<Vec<Py<pyo3::types::PyDict>>> {
    planes(near, far)?;
    let base = ts::Camera { near, far, ..ts::Camera::default() };
    let file =
        py.detach(|| tilelight::scene::camera_file::read(&path, &base, size)).map_err(|e| errors::from(e.into()))?;
    for w in &file.warnings {
        pyo3::PyErr::warn(
            py,
            &py.get_type::<pyo3::exceptions::PyUserWarning>(),
            &std::ffi::CString::new(w.to_string()).unwrap_or_default(),
            1,
        )?;
    }
    let mut views = Vec::with_capacity(file.views.len());
    for v in file.views {
        let d = pyo3::types::PyDict::new(py);
        d.set_item("name", v.name)?;
        d.set_item("camera", Camera::of(v.camera))?;
        d.set_item("width", v.width)?;
        d.set_item("height", v.height)?;
        d.set_item("image", v.image)?;
        views.push(d.unbind());
    }
    Ok(views)
}
