//! Camera files (README, "Camera files"): many views in one file, read by `render
//! --cameras` and written by `render --write-cameras`, in three layouts.
//!
//! - **`transforms.json`**, as NeRF-style datasets write it (instant-ngp, nerfstudio):
//!   intrinsics `fl_x`, `fl_y`, `cx`, `cy`, `w`, `h` (or `camera_angle_x`, and
//!   `camera_angle_y`, in radians) at the top level or per frame, and per frame a
//!   `transform_matrix`, camera to world in OpenGL's axes, and a `file_path`. Its `cx`,
//!   `cy` put the image's top-left *corner* at (0, 0), so a centred camera has `cx = w / 2`
//!   (nerfstudio's rays leave pixel (x, y) at (x + 0.5, y + 0.5)); OpenCV's K is that
//!   minus one half. A lens distortion (`k1` … `p2`) is told once as a warning: the views
//!   render as their undistorted pinhole cameras.
//! - **JSON** of views: `{"convention": …, "views": [{"name", "image", "width", "height",
//!   "K", "projection", "camera_to_world" or "world_to_camera"}, …]}`, K in OpenCV's
//!   meaning (pixel centres at integers), the pose in the named convention.
//! - **CSV**, one view a row, the same fields as columns: `width,height,fx,fy,cx,cy` and
//!   `convention`, a pose as `c2w00` … `c2w33` or `w2c00` … `w2c33` (row-major; the bottom
//!   row may be left out), and optionally `name`, `image`, `skew`, `projection`.
//!
//! A view's near and far planes are the scene camera's: none of the layouts has them.
//! Values are written with the fewest digits that read back to the same `f32`, so a file
//! written for a batch reads back to the very cameras that rendered it.

use std::collections::HashMap;
use std::path::Path;

use serde::Serialize;
use serde_json::{Map, Value};

use super::camera::{Camera, Convention, Intrinsics, Orientation, Projection};
use super::MAX_EXTENT;
use crate::error::{SceneError, Warning};

/// The largest camera file read, 1 GiB: a million views' poses, with room to spare.
pub const MAX_CAMERA_FILE: u64 = 1 << 30;

/// A camera file's layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraFormat {
    /// NeRF's `transforms.json`.
    Transforms,
    /// JSON of views with K and a pose.
    Json,
    /// CSV, one view a row.
    Csv,
}

impl CameraFormat {
    /// The layout of the file at `path`, by its name: `.csv` is CSV; a `.json` file whose
    /// name begins with `transforms` is NeRF's layout, any other `.json` file the JSON of
    /// views. (Reading looks at a JSON file's keys instead: `frames` or `views`.)
    pub fn of(path: &Path) -> Result<CameraFormat, String> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        match ext.as_deref() {
            Some("csv") => Ok(CameraFormat::Csv),
            Some("json") if stem.starts_with("transforms") => Ok(CameraFormat::Transforms),
            Some("json") => Ok(CameraFormat::Json),
            _ => Err("a camera file ends in .json (transforms*.json: NeRF's layout; other names: views with K and \
                      a pose) or .csv"
                .into()),
        }
    }
}

/// One view of a camera file.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraView {
    /// From the file's `name`, else the stem of its image's path, else `frame-N` (its
    /// index, from 0).
    pub name: String,
    pub camera: Camera,
    pub width: u32,
    pub height: u32,
    /// The image path the file names for the view, as it is written there.
    pub image: Option<String>,
}

/// A camera file's views, and what reading them tolerated.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraFile {
    pub views: Vec<CameraView>,
    /// What the file has that tilelight does not render (a lens distortion), said once.
    pub warnings: Vec<Warning>,
}

/// The views of the camera file at `path`, with `base`'s near and far planes, at the
/// file's image sizes (`size` where a `transforms.json` gives only angles). Anything
/// malformed is an error naming the view and the key (a JSON file), or the line and
/// column (CSV), and saying what is allowed. A lens distortion is a warning: the views
/// render as their undistorted pinhole cameras.
pub fn read(path: &Path, base: &Camera, size: (u32, u32)) -> Result<CameraFile, SceneError> {
    let text = super::input::read_text(path, "camera file", MAX_CAMERA_FILE)?;
    let err = |line: Option<usize>, message: String| SceneError { file: path.to_path_buf(), line, message };
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let (views, warnings) = match ext.as_deref() {
        Some("csv") => (read_csv(&text, base).map_err(|(line, m)| err(line, m))?, Vec::new()),
        Some("json") => {
            let root: Value =
                serde_json::from_str(&text).map_err(|e| err(Some(e.line()), format!("is not JSON: {e}")))?;
            let Value::Object(root) = root else {
                return Err(err(None, "is not a JSON object; a camera file holds `frames` or `views`".into()));
            };
            match (root.get("frames"), root.get("views")) {
                (Some(_), None) => read_transforms(&root, base, size),
                (None, Some(_)) => read_views(&root, base).map(|v| (v, Vec::new())),
                (Some(_), Some(_)) => Err("has both `frames` (transforms.json) and `views`; give one".into()),
                (None, None) => {
                    Err("has neither `frames` (a transforms.json) nor `views` (views with K and a pose)".into())
                }
            }
            .map_err(|m| err(None, m))?
        }
        _ => return Err(err(None, "a camera file ends in .json or .csv".into())),
    };
    if views.is_empty() {
        return Err(err(None, "has no views".into()));
    }
    let warnings =
        warnings.into_iter().map(|message| Warning { file: path.to_path_buf(), line: None, message }).collect();
    Ok(CameraFile { views, warnings })
}

/// A view of a batch to write into a camera file.
#[derive(Clone, Copy, Debug)]
pub struct WrittenView<'a> {
    pub name: &'a str,
    /// Its image's path, relative to the camera file's folder.
    pub image: Option<&'a str>,
    pub camera: &'a Camera,
    pub width: u32,
    pub height: u32,
}

/// The text of a camera file of `views` in `format`: K as each camera renders
/// ([`Camera::intrinsics`]), the pose from its eye and axes ([`Camera::orientation`]),
/// JSON of views and CSV in OpenCV's axes, `transforms.json` in OpenGL's. A
/// `transforms.json` has no orthographic or skewed camera: either is an error naming the
/// view.
pub fn encode(format: CameraFormat, views: &[WrittenView]) -> Result<String, String> {
    match format {
        CameraFormat::Transforms => encode_transforms(views),
        CameraFormat::Json => encode_views(views),
        CameraFormat::Csv => encode_csv(views),
    }
}

// ---- reading ----------------------------------------------------------------------------

/// Where a value is, for messages: `frames[3].fl_x`, `views[0].K`, or a top-level key.
fn at(list: &str, index: Option<usize>, key: &str) -> String {
    match index {
        Some(i) => format!("{list}[{i}].{key}"),
        None => key.to_string(),
    }
}

fn number(v: &Value, at: &str) -> Result<f64, String> {
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(format!("{at}: {v} is not a number; allowed: a finite number")),
    }
}

/// An image size: a whole number of pixels (written `1080` or, as colmap2nerf writes it,
/// `1080.0`).
fn extent(v: &Value, at: &str) -> Result<u32, String> {
    match v.as_f64() {
        Some(n) if n.fract() == 0.0 && (1.0..=MAX_EXTENT as f64).contains(&n) => Ok(n as u32),
        _ => Err(format!("{at}: {v} is not an image size; allowed: a whole number of pixels, 1 to {MAX_EXTENT}")),
    }
}

fn text<'a>(v: &'a Value, at: &str) -> Result<&'a str, String> {
    v.as_str().ok_or_else(|| format!("{at}: {v} is not a string"))
}

/// A matrix of `R` rows of `C` numbers.
fn matrix<const R: usize, const C: usize>(v: &Value, at: &str) -> Result<[[f64; C]; R], String> {
    let shape = || format!("{at}: is not {R} rows of {C} numbers (row-major, as [[…], …])");
    let rows = v.as_array().filter(|r| r.len() == R).ok_or_else(shape)?;
    let mut m = [[0.0; C]; R];
    for (i, row) in rows.iter().enumerate() {
        let row = row.as_array().filter(|r| r.len() == C).ok_or_else(shape)?;
        for (j, x) in row.iter().enumerate() {
            m[i][j] = number(x, &format!("{at}[{i}][{j}]"))?;
        }
    }
    Ok(m)
}

/// A camera at a pose with intrinsics `k`, `base`'s planes.
fn posed(base: &Camera, (eye, orientation): (glam::Vec3, Orientation), projection: Projection) -> Camera {
    Camera { near: base.near, far: base.far, projection, ..Camera::posed(eye, orientation) }
}

/// The pose of a matrix, checked: a rigid motion, its eye within the world's limits.
fn pose(convention: Convention, rows: [[f64; 4]; 4], c2w: bool, at: &str) -> Result<(glam::Vec3, Orientation), String> {
    let pose = convention.pose(rows, c2w).map_err(|e| format!("{at}: {e}"))?;
    super::limits::check_point("the camera's position", pose.0).map_err(|e| format!("{at}: {e}"))?;
    Ok(pose)
}

fn checked(k: Intrinsics, at: &str) -> Result<Intrinsics, String> {
    k.check().map(|()| k).map_err(|e| format!("{at}: {e}"))
}

/// A view's name from its image path: the file's stem.
fn name_of(image: Option<&str>, index: usize) -> String {
    image
        .and_then(|p| Path::new(p).file_stem())
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .map_or_else(|| format!("frame-{index}"), str::to_string)
}

/// The camera models of nerfstudio's `camera_model` that are pinhole cameras (the radial
/// ones with their distortion at 0).
const PINHOLE_MODELS: [&str; 5] = ["OPENCV", "PINHOLE", "SIMPLE_PINHOLE", "SIMPLE_RADIAL", "RADIAL"];
const DISTORTION: [&str; 6] = ["k1", "k2", "k3", "k4", "p1", "p2"];

fn read_transforms(
    root: &Map<String, Value>,
    base: &Camera,
    size: (u32, u32),
) -> Result<(Vec<CameraView>, Vec<String>), String> {
    let frames = root["frames"].as_array().ok_or("frames: is not a list of frames")?;
    let mut views = Vec::with_capacity(frames.len());
    // The first distortion met, told once for the file.
    let mut distortion = None;
    for (i, frame) in frames.iter().enumerate() {
        let frame = frame.as_object().ok_or_else(|| format!("frames[{i}]: is not an object"))?;
        // A key of the frame's own, else the file's.
        let get = |key: &str| match frame.get(key) {
            Some(v) => Some((v, at("frames", Some(i), key))),
            None => root.get(key).map(|v| (v, key.to_string())),
        };
        if let Some((v, at)) = get("camera_model") {
            let model = text(v, &at)?;
            if !PINHOLE_MODELS.contains(&model) {
                return Err(format!(
                    "{at}: \"{model}\" is not a pinhole camera; allowed: {} (tilelight renders pinhole cameras)",
                    PINHOLE_MODELS.join(", ")
                ));
            }
        }
        for key in DISTORTION {
            if let Some((v, at)) = get(key) {
                if number(v, &at)? != 0.0 && distortion.is_none() {
                    distortion = Some(format!(
                        "{at} = {v} is a lens distortion ({}), which tilelight does not render: every view renders as \
                         its undistorted pinhole camera (undistort the dataset's images to compare with them)",
                        DISTORTION.join(", ")
                    ));
                }
            }
        }
        let (w, h) = match (get("w"), get("h")) {
            (Some((w, wa)), Some((h, ha))) => (extent(w, &wa)?, extent(h, &ha)?),
            (None, None) => {
                if let Some(key) = ["fl_x", "fl_y", "cx", "cy"].into_iter().find(|k| get(k).is_some()) {
                    return Err(format!(
                        "{}: is in pixels of an image of w × h pixels, and the file has no `w` and `h`",
                        get(key).map(|(_, a)| a).unwrap_or_default()
                    ));
                }
                size
            }
            (Some((_, a)), None) | (None, Some((_, a))) => {
                return Err(format!("{a}: is given without the other of `w` and `h`; give both"))
            }
        };
        // A focal length in pixels, or from a field of view across `pixels`.
        let focal = |key: &str, angle: &str, pixels: u32| -> Result<Option<f64>, String> {
            if let Some((v, at)) = get(key) {
                return number(v, &at).map(Some);
            }
            let Some((v, at)) = get(angle) else { return Ok(None) };
            let a = number(v, &at)?;
            if !(a > 0.0 && a < std::f64::consts::PI) {
                return Err(format!("{at}: {a} is out of range; allowed: 0 < angle < π (radians)"));
            }
            Ok(Some(0.5 * pixels as f64 / (a / 2.0).tan()))
        };
        let (fx, fy) = match (focal("fl_x", "camera_angle_x", w)?, focal("fl_y", "camera_angle_y", h)?) {
            (Some(fx), Some(fy)) => (fx, fy),
            (Some(f), None) | (None, Some(f)) => (f, f),
            (None, None) => {
                return Err(format!(
                    "{}: has no focal length; give `fl_x` (pixels) or `camera_angle_x` (radians)",
                    at("frames", Some(i), "fl_x")
                ))
            }
        };
        // transforms.json's principal point is the OpenCV one plus a half pixel.
        let centre = |key: &str, pixels: u32| -> Result<f64, String> {
            match get(key) {
                Some((v, at)) => Ok(number(v, &at)? - 0.5),
                None => Ok(pixels as f64 / 2.0 - 0.5),
            }
        };
        let (cx, cy) = (centre("cx", w)?, centre("cy", h)?);
        let k =
            Intrinsics { fx: fx as f32, fy: fy as f32, cx: cx as f32, cy: cy as f32, skew: 0.0, width: w, height: h };
        let k = checked(k, &at("frames", Some(i), "fl_x"))?;
        let key = at("frames", Some(i), "transform_matrix");
        let m = frame.get("transform_matrix").ok_or_else(|| format!("{key}: is missing (camera to world, 4×4)"))?;
        let pose = pose(Convention::OpenGl, matrix::<4, 4>(m, &key)?, true, &key)?;
        let image = match frame.get("file_path") {
            Some(v) => Some(text(v, &at("frames", Some(i), "file_path"))?.to_string()),
            None => None,
        };
        views.push(CameraView {
            name: name_of(image.as_deref(), i),
            camera: posed(base, pose, Projection::Intrinsics(k)),
            width: w,
            height: h,
            image,
        });
    }
    Ok((views, distortion.into_iter().collect()))
}

/// A convention by name, for the value at `at`.
fn convention(v: &Value, at: &str) -> Result<Convention, String> {
    let name = text(v, at)?;
    Convention::named(name).ok_or_else(|| {
        format!(
            "{at}: \"{name}\" is not a convention; allowed: {}",
            Convention::NAMES.map(|n| format!("\"{n}\"")).join(", ")
        )
    })
}

/// The projection a K gives: `perspective` (default) or `orthographic`.
fn projection(name: Option<&str>, k: Intrinsics, at: &str) -> Result<Projection, String> {
    match name {
        None | Some("perspective") => Ok(Projection::Intrinsics(k)),
        Some("orthographic") => Ok(Projection::OrthographicIntrinsics(k)),
        Some(other) => {
            Err(format!("{at}: \"{other}\" is not a projection; allowed: \"perspective\", \"orthographic\""))
        }
    }
}

const VIEW_KEYS: [&str; 9] =
    ["name", "image", "width", "height", "K", "projection", "convention", "camera_to_world", "world_to_camera"];

fn read_views(root: &Map<String, Value>, base: &Camera) -> Result<Vec<CameraView>, String> {
    let list = root["views"].as_array().ok_or("views: is not a list of views")?;
    let shared = root.get("convention").map(|v| convention(v, "convention")).transpose()?;
    let mut views = Vec::with_capacity(list.len());
    for (i, view) in list.iter().enumerate() {
        let at = |key: &str| at("views", Some(i), key);
        let view = view.as_object().ok_or_else(|| format!("views[{i}]: is not an object"))?;
        if let Some(key) = view.keys().find(|k| !VIEW_KEYS.contains(&k.as_str())) {
            return Err(format!("{}: is not a key of a view; allowed: {}", at(key), VIEW_KEYS.join(", ")));
        }
        let need = |key: &str| view.get(key).ok_or_else(|| format!("{}: is missing", at(key)));
        let (width, height) = (extent(need("width")?, &at("width"))?, extent(need("height")?, &at("height"))?);
        let kk = matrix::<3, 3>(need("K")?, &at("K"))?;
        if kk[1][0] != 0.0 || kk[2] != [0.0, 0.0, 1.0] {
            return Err(format!("{}: is not an intrinsic matrix [[fx, skew, cx], [0, fy, cy], [0, 0, 1]]", at("K")));
        }
        let k = Intrinsics {
            fx: kk[0][0] as f32,
            fy: kk[1][1] as f32,
            cx: kk[0][2] as f32,
            cy: kk[1][2] as f32,
            skew: kk[0][1] as f32,
            width,
            height,
        };
        let k = checked(k, &at("K"))?;
        let name = view.get("projection").map(|v| text(v, &at("projection"))).transpose()?;
        let projection = projection(name, k, &at("projection"))?;
        let convention = match view.get("convention") {
            Some(v) => convention(v, &at("convention"))?,
            None => shared
                .ok_or_else(|| format!("{}: is missing, and the file has none for every view", at("convention")))?,
        };
        let (key, m, c2w) = match (view.get("camera_to_world"), view.get("world_to_camera")) {
            (Some(m), None) => ("camera_to_world", m, true),
            (None, Some(m)) => ("world_to_camera", m, false),
            (Some(_), Some(_)) => {
                return Err(format!("{}: and camera_to_world are one pose; give one", at("world_to_camera")))
            }
            (None, None) => return Err(format!("{}: is missing (or world_to_camera)", at("camera_to_world"))),
        };
        let pose = pose(convention, matrix::<4, 4>(m, &at(key))?, c2w, &at(key))?;
        let image = view.get("image").map(|v| text(v, &at("image")).map(str::to_string)).transpose()?;
        let name = match view.get("name") {
            Some(v) => text(v, &at("name"))?.to_string(),
            None => name_of(image.as_deref(), i),
        };
        views.push(CameraView { name, camera: posed(base, pose, projection), width, height, image });
    }
    Ok(views)
}

const CSV_TEXT: [&str; 4] = ["name", "image", "projection", "convention"];
const CSV_NUMBERS: [&str; 7] = ["width", "height", "fx", "fy", "cx", "cy", "skew"];

/// A CSV error: its line and what was wrong.
type CsvError = (Option<usize>, String);

fn read_csv(text: &str, base: &Camera) -> Result<Vec<CameraView>, CsvError> {
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(text.as_bytes());
    let line = |e: &csv::Error| e.position().map(|p| p.line() as usize);
    let headers = reader.headers().map_err(|e| (line(&e), format!("is not CSV: {e}")))?.clone();
    // Each column's index by name; every name known, none twice.
    let pose_columns = |prefix: &'static str| (0..16).map(move |k| format!("{prefix}{}{}", k / 4, k % 4));
    let known: Vec<String> = CSV_TEXT
        .iter()
        .chain(&CSV_NUMBERS)
        .map(|s| s.to_string())
        .chain(pose_columns("c2w"))
        .chain(pose_columns("w2c"))
        .collect();
    let mut column: HashMap<&str, usize> = HashMap::new();
    for (i, name) in headers.iter().enumerate() {
        if !known.iter().any(|k| k == name) {
            return Err((
                Some(1),
                format!(
                    "column `{name}` is not one; allowed: {}, {}, c2w00 … c2w33 or w2c00 … w2c33",
                    CSV_TEXT.join(", "),
                    CSV_NUMBERS.join(", ")
                ),
            ));
        }
        if column.insert(name, i).is_some() {
            return Err((Some(1), format!("column `{name}` is given twice")));
        }
    }
    for required in ["width", "height", "fx", "fy", "cx", "cy", "convention"] {
        if !column.contains_key(required) {
            return Err((Some(1), format!("has no column `{required}`")));
        }
    }
    let has = |prefix: &str, rows: std::ops::Range<usize>| {
        rows.flat_map(|r| (0..4).map(move |c| format!("{prefix}{r}{c}")))
            .map(|n| column.contains_key(n.as_str()))
            .collect::<Vec<_>>()
    };
    let (prefix, c2w) = match (has("c2w", 0..3).iter().any(|&b| b), has("w2c", 0..3).iter().any(|&b| b)) {
        (true, false) => ("c2w", true),
        (false, true) => ("w2c", false),
        (true, true) => return Err((Some(1), "has columns of both c2w and w2c; a view has one pose".into())),
        (false, false) => return Err((Some(1), "has no pose: columns c2w00 … c2w23 (or w2c00 … w2c23)".into())),
    };
    for (rows, what) in [(0..3, "c2w00 … c2w23"), (3..4, "all four of the bottom row or none")] {
        let given = has(prefix, rows.clone());
        if given.iter().any(|&b| !b) && (rows.start == 0 || given.iter().any(|&b| b)) {
            return Err((Some(1), format!("has some of the pose's columns but not {}", what.replace("c2w", prefix))));
        }
    }
    let mut views = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| (line(&e), format!("is not CSV: {e}")))?;
        let l = record.position().map(|p| p.line() as usize);
        let field = |name: &str| column.get(name).and_then(|&c| record.get(c)).filter(|s| !s.is_empty());
        let num = |name: &str| -> Result<Option<f64>, CsvError> {
            match field(name) {
                None => Ok(None),
                Some(s) => match s.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(Some(x)),
                    _ => Err((l, format!("column {name}: `{s}` is not a finite number"))),
                },
            }
        };
        let need = |name: &str| num(name)?.ok_or_else(|| (l, format!("column {name}: is empty")));
        let size = |name: &str| -> Result<u32, CsvError> {
            let x = need(name)?;
            match x.fract() == 0.0 && (1.0..=MAX_EXTENT as f64).contains(&x) {
                true => Ok(x as u32),
                false => {
                    Err((l, format!("column {name}: {x} is not an image size; allowed: 1 to {MAX_EXTENT} pixels")))
                }
            }
        };
        let (width, height) = (size("width")?, size("height")?);
        let k = Intrinsics {
            fx: need("fx")? as f32,
            fy: need("fy")? as f32,
            cx: need("cx")? as f32,
            cy: need("cy")? as f32,
            skew: num("skew")?.unwrap_or(0.0) as f32,
            width,
            height,
        };
        let k = checked(k, "column fx").map_err(|e| (l, e))?;
        let projection = projection(field("projection"), k, "column projection").map_err(|e| (l, e))?;
        let name = field("convention").ok_or_else(|| (l, "column convention: is empty".to_string()))?;
        let convention = convention(&Value::String(name.into()), "column convention").map_err(|e| (l, e))?;
        let mut rows = [[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
        for (r, row) in rows.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                let name = format!("{prefix}{r}{c}");
                if column.contains_key(name.as_str()) {
                    *v = need(&name)?;
                }
            }
        }
        let pose = pose(convention, rows, c2w, &format!("columns {prefix}00 … {prefix}33")).map_err(|e| (l, e))?;
        let image = field("image").map(str::to_string);
        let name = field("name").map_or_else(|| name_of(image.as_deref(), i), str::to_string);
        views.push(CameraView { name, camera: posed(base, pose, projection), width, height, image });
    }
    Ok(views)
}

// ---- writing ----------------------------------------------------------------------------

#[derive(Serialize, PartialEq)]
struct TransformsIntrinsics {
    camera_model: &'static str,
    fl_x: f32,
    fl_y: f32,
    // f64: the half pixel added to an f32 exactly.
    cx: f64,
    cy: f64,
    w: u32,
    h: u32,
    camera_angle_x: f64,
    camera_angle_y: f64,
}

#[derive(Serialize)]
struct TransformsFrame {
    #[serde(skip_serializing_if = "Option::is_none")]
    file_path: Option<String>,
    transform_matrix: [[f32; 4]; 4],
    #[serde(flatten)]
    intrinsics: Option<TransformsIntrinsics>,
}

#[derive(Serialize)]
struct Transforms {
    #[serde(flatten)]
    intrinsics: Option<TransformsIntrinsics>,
    frames: Vec<TransformsFrame>,
}

fn encode_transforms(views: &[WrittenView]) -> Result<String, String> {
    let mut all = Vec::with_capacity(views.len());
    for v in views {
        let k = v.camera.intrinsics(v.width, v.height);
        if v.camera.is_orthographic() {
            return Err(format!(
                "view `{}` is orthographic, and a transforms.json holds pinhole cameras only; write a .json of views \
                 or a .csv",
                v.name
            ));
        }
        if k.skew != 0.0 {
            return Err(format!(
                "view `{}` has a skewed K, which a transforms.json cannot hold; write a .json of views or a .csv",
                v.name
            ));
        }
        all.push(TransformsIntrinsics {
            camera_model: "OPENCV",
            fl_x: k.fx,
            fl_y: k.fy,
            cx: k.cx as f64 + 0.5,
            cy: k.cy as f64 + 0.5,
            w: v.width,
            h: v.height,
            camera_angle_x: 2.0 * (0.5 * v.width as f64 / k.fx as f64).atan(),
            camera_angle_y: 2.0 * (0.5 * v.height as f64 / k.fy as f64).atan(),
        });
    }
    // One set of intrinsics for the file when every view has it, else each frame's own.
    let shared = all.windows(2).all(|w| w[0] == w[1]);
    let mut frames = Vec::with_capacity(views.len());
    let mut intrinsics = None;
    for (v, k) in views.iter().zip(all) {
        let own = match shared {
            true => {
                intrinsics.get_or_insert(k);
                None
            }
            false => Some(k),
        };
        frames.push(TransformsFrame {
            file_path: v.image.map(str::to_string),
            transform_matrix: v.camera.camera_to_world(Convention::OpenGl),
            intrinsics: own,
        });
    }
    serde_json::to_string_pretty(&Transforms { intrinsics, frames }).map_err(|e| e.to_string())
}

#[derive(Serialize)]
#[allow(non_snake_case)]
struct JsonView<'a> {
    name: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    image: Option<&'a str>,
    width: u32,
    height: u32,
    projection: &'static str,
    K: [[f32; 3]; 3],
    camera_to_world: [[f32; 4]; 4],
}

#[derive(Serialize)]
struct JsonViews<'a> {
    convention: &'static str,
    views: Vec<JsonView<'a>>,
}

fn projection_name(camera: &Camera) -> &'static str {
    if camera.is_orthographic() {
        "orthographic"
    } else {
        "perspective"
    }
}

fn encode_views(views: &[WrittenView]) -> Result<String, String> {
    let views = views
        .iter()
        .map(|v| {
            let k = v.camera.intrinsics(v.width, v.height);
            JsonView {
                name: v.name,
                image: v.image,
                width: v.width,
                height: v.height,
                projection: projection_name(v.camera),
                K: [[k.fx, k.skew, k.cx], [0.0, k.fy, k.cy], [0.0, 0.0, 1.0]],
                camera_to_world: v.camera.camera_to_world(Convention::OpenCv),
            }
        })
        .collect();
    serde_json::to_string_pretty(&JsonViews { convention: "opencv", views }).map_err(|e| e.to_string())
}

fn encode_csv(views: &[WrittenView]) -> Result<String, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let pose: Vec<String> = (0..16).map(|k| format!("c2w{}{}", k / 4, k % 4)).collect();
    let header = ["name", "image", "width", "height", "fx", "fy", "cx", "cy", "skew", "projection", "convention"];
    w.write_record(header.iter().map(|s| s.to_string()).chain(pose)).map_err(|e| e.to_string())?;
    for v in views {
        let k = v.camera.intrinsics(v.width, v.height);
        let mut row =
            vec![v.name.to_string(), v.image.unwrap_or("").to_string(), v.width.to_string(), v.height.to_string()];
        row.extend([k.fx, k.fy, k.cx, k.cy, k.skew].map(|x| x.to_string()));
        row.extend([projection_name(v.camera).to_string(), "opencv".to_string()]);
        row.extend(v.camera.camera_to_world(Convention::OpenCv).iter().flatten().map(|x| x.to_string()));
        w.write_record(row).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests;
