//! Cameras (docs/lighting-model.md, "Cameras"): where a camera looks from and how it
//! projects. A camera is a pose (eye, target, up as a look-at; or a pose matrix's axes) and a projection: a vertical
//! field of view, an orthographic window, or an intrinsic matrix K in OpenCV's meaning,
//! perspective or orthographic. Poses given as matrices in the OpenCV, OpenGL or Blender
//! conventions become a camera's eye and axes (`Convention::pose`).

use glam::{DMat3, DVec3, Mat4, Vec3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// The vertical field of view of a perspective camera, in degrees.
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
    pub projection: Projection,
    /// The camera's axes when a pose matrix gave them (then `target` is `eye + forward`
    /// and `up` is `up`); `None`: from `eye`, `target` and `up`, as a look-at pose.
    pub orientation: Option<Orientation>,
}

/// A camera's unit axes in world space: right, up, and the view direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orientation {
    pub right: Vec3,
    pub up: Vec3,
    pub forward: Vec3,
}

/// How a camera projects the world onto its image.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Projection {
    /// Rays from the eye, spread over the vertical field of view `fov_y_deg`.
    #[default]
    Perspective,
    /// Rays parallel to the view direction, from a window `height` world units tall (and
    /// `height` × the image's aspect wide) centred on the eye.
    Orthographic { height: f32 },
    /// Rays from the eye through the pixels of an intrinsic matrix K.
    Intrinsics(Intrinsics),
    /// Rays parallel to the view direction, from the window an orthographic K gives (its
    /// `fx`, `fy` in pixels per world unit).
    OrthographicIntrinsics(Intrinsics),
}

/// An intrinsic matrix `K = [[fx, skew, cx], [0, fy, cy], [0, 0, 1]]` for an image of
/// `width` × `height` pixels, as OpenCV means it: the camera's x runs right, y down, z
/// along the view; a point (X, Y, Z) there lands on the image at
/// `u = fx X / Z + skew Y / Z + cx`, `v = fy Y / Z + cy` (orthographic: `u = fx X + skew Y + cx`,
/// `v = fy Y + cy`), and pixel (x, y) has its centre at u = x, v = y: the top-left pixel's
/// centre is (0, 0). (tilelight's own pixel centres lie at x + 0.5; the conversion is
/// made here, once.) A view of another size scales K with it ([`Intrinsics::scaled`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    pub fx: f32,
    pub fy: f32,
    pub cx: f32,
    pub cy: f32,
    pub skew: f32,
    /// The image size K is given for.
    pub width: u32,
    pub height: u32,
}

impl Intrinsics {
    /// The same camera at `width` × `height` pixels: each axis scaled by the ratio of the
    /// sizes, pixel centres kept on pixel centres (u + 0.5 scales, as the image does).
    pub fn scaled(&self, width: u32, height: u32) -> Intrinsics {
        if (width, height) == (self.width, self.height) {
            return *self;
        }
        let (sx, sy) = (width as f32 / self.width as f32, height as f32 / self.height as f32);
        Intrinsics {
            fx: self.fx * sx,
            fy: self.fy * sy,
            cx: (self.cx + 0.5) * sx - 0.5,
            cy: (self.cy + 0.5) * sy - 0.5,
            skew: self.skew * sx,
            width,
            height,
        }
    }

    /// Every value finite, `fx` and `fy` positive: else what is wrong, for a message.
    pub fn check(&self) -> Result<(), String> {
        let Intrinsics { fx, fy, cx, cy, skew, .. } = *self;
        if !(fx > 0.0 && fy > 0.0 && fx.is_finite() && fy.is_finite()) {
            return Err(format!("fx {fx} and fy {fy}; allowed: finite numbers > 0 (pixels)"));
        }
        if !(cx.is_finite() && cy.is_finite() && skew.is_finite()) {
            return Err(format!("cx {cx}, cy {cy} and skew {skew} must be finite"));
        }
        Ok(())
    }
}

/// The axes of a camera's own frame in a pose matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convention {
    /// x right, y down, the camera looking along +z (OpenCV, COLMAP).
    OpenCv,
    /// x right, y up, the camera looking along −z (OpenGL, glTF, NeRF's transforms.json).
    OpenGl,
    /// Blender's camera-to-world `matrix_world`: the same axes as OpenGL's.
    Blender,
}

/// The largest error a pose's rotation may have: each entry of RᵀR within this of the
/// identity's (rotations stored in f32 text files are orthonormal to about 10⁻⁷).
pub const ROTATION_TOLERANCE: f64 = 1e-4;

impl Convention {
    pub const NAMES: [&'static str; 3] = ["opencv", "opengl", "blender"];

    pub fn named(name: &str) -> Option<Convention> {
        match name {
            "opencv" => Some(Convention::OpenCv),
            "opengl" => Some(Convention::OpenGl),
            "blender" => Some(Convention::Blender),
            _ => None,
        }
    }

    /// The eye and axes of a row-major 4×4 pose matrix, `camera_to_world` or else
    /// world-to-camera, in this convention. A matrix
    /// that is not a rigid motion (a bottom row other than (0, 0, 0, 1), a rotation part
    /// that is not orthonormal within [`ROTATION_TOLERANCE`], a reflection, a value that
    /// is not finite) is an error saying which.
    pub fn pose(self, rows: [[f64; 4]; 4], camera_to_world: bool) -> Result<(Vec3, Orientation), String> {
        if rows.iter().flatten().any(|v| !v.is_finite()) {
            return Err("has a value that is not finite".into());
        }
        if rows[3] != [0.0, 0.0, 0.0, 1.0] {
            return Err(format!("has the bottom row {:?}; a pose's is [0, 0, 0, 1]", rows[3]));
        }
        let r = DMat3::from_cols_array_2d(&[0, 1, 2].map(|c| [rows[0][c], rows[1][c], rows[2][c]]));
        let t = DVec3::new(rows[0][3], rows[1][3], rows[2][3]);
        let gram = r.transpose() * r;
        let worst = (gram - DMat3::IDENTITY).to_cols_array().iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if worst > ROTATION_TOLERANCE {
            return Err(format!(
                "is not a rigid motion: its rotation part is off orthonormal by {worst:.2e} (allowed: \
                 {ROTATION_TOLERANCE:.0e}), so it scales or shears"
            ));
        }
        if r.determinant() < 0.0 {
            return Err("is not a rigid motion: its rotation part is a reflection (determinant −1)".into());
        }
        // Camera to world: the camera's axes are R's columns, its centre t.
        let (r, eye) = if camera_to_world { (r, t) } else { (r.transpose(), -(r.transpose() * t)) };
        let (right, up, forward) = match self {
            Convention::OpenCv => (r.x_axis, -r.y_axis, r.z_axis),
            Convention::OpenGl | Convention::Blender => (r.x_axis, r.y_axis, -r.z_axis),
        };
        // Axes orthonormal as f32 stores them are kept as they are, so that a pose written
        // by `--write-cameras` reads back to the very same camera; others are made so
        // (Gram–Schmidt from the view direction, then up).
        let (right, up, forward) = match worst <= 1e-6 {
            true => (right, up, forward),
            false => {
                let f = forward.normalize();
                let u = (up - f * up.dot(f)).normalize();
                (f.cross(u), u, f)
            }
        };
        let orientation = Orientation { right: right.as_vec3(), up: up.as_vec3(), forward: forward.as_vec3() };
        Ok((eye.as_vec3(), orientation))
    }
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_deg: 45.0,
            near: 0.1,
            far: 100.0,
            projection: Projection::Perspective,
            orientation: None,
        }
    }
}

/// A view's pixel rays in world space, in f64: at NDC (x, y) (pixel centres at
/// `x = 2 (i + 0.5) / width − 1`, y up), a perspective ray leaves the eye along
/// `centre + x · right + y · up`; an orthographic one leaves `eye + centre + x · right +
/// y · up` along `forward`. `forward` is the unit view direction; a perspective `centre`
/// has `centre · forward = 1`, and `right`, `up` are perpendicular to `forward`.
#[derive(Clone, Copy, Debug)]
pub struct Rays {
    pub forward: DVec3,
    pub centre: DVec3,
    pub right: DVec3,
    pub up: DVec3,
    pub orthographic: bool,
}

impl Camera {
    /// A camera at `eye` with the axes of a pose: looking along `forward`, the target one
    /// unit ahead.
    pub fn posed(eye: Vec3, orientation: Orientation) -> Camera {
        Camera {
            eye,
            target: eye + orientation.forward,
            up: orientation.up,
            orientation: Some(orientation),
            ..Camera::default()
        }
    }

    /// Its unit axes in f32: a pose's own, or those of the look-at pose of `eye`, `target`
    /// and `up` (forward toward the target, right = forward × up, up = right × forward),
    /// made in f64 and rounded once, as a pose matrix's are: a look-at pose and the
    /// matrix of the same axes give the same camera, bit for bit.
    pub fn orientation(&self) -> Orientation {
        if let Some(o) = self.orientation {
            return o;
        }
        let (eye, target, up) = (self.eye.as_dvec3(), self.target.as_dvec3(), self.up.as_dvec3());
        let forward = (target - eye).normalize();
        let right = forward.cross(up).normalize();
        let up = right.cross(forward);
        Orientation { right: right.as_vec3(), up: up.as_vec3(), forward: forward.as_vec3() }
    }

    /// World to view space (x right, y up, looking along −z), from [`Camera::orientation`]
    /// (the matrix `look_at_rh` builds from the same axes).
    pub fn view(&self) -> Mat4 {
        let Orientation { right: s, up: u, forward: f } = self.orientation();
        let e = self.eye;
        Mat4::from_cols(
            glam::Vec4::new(s.x, u.x, -f.x, 0.0),
            glam::Vec4::new(s.y, u.y, -f.y, 0.0),
            glam::Vec4::new(s.z, u.z, -f.z, 0.0),
            glam::Vec4::new(-e.dot(s), -e.dot(u), e.dot(f), 1.0),
        )
    }

    /// Its camera-to-world matrix in `convention`'s axes, row-major: the pose
    /// [`Convention::pose`] reads back to this camera's eye and axes, bit for bit.
    pub fn camera_to_world(&self, convention: Convention) -> [[f32; 4]; 4] {
        let Orientation { right, up, forward } = self.orientation();
        let (x, y, z) = match convention {
            Convention::OpenCv => (right, -up, forward),
            Convention::OpenGl | Convention::Blender => (right, up, -forward),
        };
        let e = self.eye;
        [[x.x, y.x, z.x, e.x], [x.y, y.y, z.y, e.y], [x.z, y.z, z.z, e.z], [0.0, 0.0, 0.0, 1.0]]
    }

    /// The camera's unit axes (forward, right, up) in f64.
    pub fn axes(&self) -> (DVec3, DVec3, DVec3) {
        let o = self.orientation();
        (o.forward.as_dvec3(), o.right.as_dvec3(), o.up.as_dvec3())
    }

    /// Whether its rays are parallel.
    pub fn is_orthographic(&self) -> bool {
        matches!(self.projection, Projection::Orthographic { .. } | Projection::OrthographicIntrinsics(_))
    }

    /// The intrinsic matrix of its projection at `width` × `height` pixels: K itself
    /// (scaled), or the K of a field of view or window (square pixels, centred). Every
    /// projection is rendered through it, so a camera written as K (`--write-cameras`)
    /// renders as the camera it came from.
    pub fn intrinsics(&self, width: u32, height: u32) -> Intrinsics {
        let centred = |f: f32| Intrinsics {
            fx: f,
            fy: f,
            cx: width as f32 / 2.0 - 0.5,
            cy: height as f32 / 2.0 - 0.5,
            skew: 0.0,
            width,
            height,
        };
        match self.projection {
            Projection::Perspective => centred(height as f32 / 2.0 / (self.fov_y_deg.to_radians() / 2.0).tan()),
            Projection::Orthographic { height: h } => centred(height as f32 / h),
            Projection::Intrinsics(k) | Projection::OrthographicIntrinsics(k) => k.scaled(width, height),
        }
    }

    /// The pixel rays of a `width` × `height` view.
    pub fn rays(&self, width: u32, height: u32) -> Rays {
        let (forward, right, up) = self.axes();
        let orthographic = self.is_orthographic();
        let (rx, ry) = (width as f64 / 2.0, height as f64 / 2.0);
        // OpenCV: Y = (v − cy) / fy, X = (u − cx − skew Y) / fx, with u = (x + 1) W/2 − 0.5
        // and v = (1 − y) H/2 − 0.5 at NDC (x, y): affine in x and y.
        let k = self.intrinsics(width, height);
        let (fx, fy, cx, cy, s) = (k.fx as f64, k.fy as f64, k.cx as f64, k.cy as f64, k.skew as f64);
        let y0 = (ry - 0.5 - cy) / fy;
        let x0 = (rx - 0.5 - cx - s * y0) / fx;
        let centre = right * x0 - up * y0 + if orthographic { DVec3::ZERO } else { forward };
        let r = right * (rx / fx);
        let u = up * (ry / fy) + right * (s * ry / (fy * fx));
        Rays { forward, centre, right: r, up: u, orthographic }
    }

    /// World to clip space: right-handed view, depth in [0, 1], +Y up in NDC, through
    /// [`Camera::intrinsics`]. Perspective: `z = far (d − near) / (d (far − near))` at eye
    /// depth d, clip w = d. Orthographic: depth linear from near (0) to far (1), clip w = 1.
    pub fn view_proj(&self, width: u32, height: u32) -> Mat4 {
        let (near, far) = (self.near, self.far);
        // In view space (x right, y up, looking along −z), X = x, Y = −y, Z = −z in
        // OpenCV's; the NDC x of u is 2 (u + 0.5) / W − 1, its y 1 − 2 (v + 0.5) / H.
        let k = self.intrinsics(width, height);
        let (w, h) = (width as f32, height as f32);
        let (ax, sx, bx) = (2.0 * k.fx / w, 2.0 * k.skew / w, 2.0 * (k.cx + 0.5) / w - 1.0);
        let (ay, by) = (2.0 * k.fy / h, 1.0 - 2.0 * (k.cy + 0.5) / h);
        let rows = if self.is_orthographic() {
            let depth = 1.0 / (far - near);
            [[ax, -sx, 0.0, bx], [0.0, ay, 0.0, by], [0.0, 0.0, -depth, -near * depth], [0.0, 0.0, 0.0, 1.0]]
        } else {
            let depth = far / (far - near);
            [[ax, -sx, -bx, 0.0], [0.0, ay, -by, 0.0], [0.0, 0.0, -depth, -near * depth], [0.0, 0.0, -1.0, 0.0]]
        };
        Mat4::from_cols_array_2d(&rows).transpose() * self.view()
    }

    /// The view window's height at distance `depth` along the view, in world units (for
    /// the view's principal column): 2 · depth · tan(fov_y / 2) in perspective (depth ·
    /// height / fy for a K, with the height K is given for), the window's own height
    /// orthographically.
    pub fn window_height(&self, depth: f32) -> f32 {
        match self.projection {
            Projection::Perspective => 2.0 * depth * (self.fov_y_deg.to_radians() / 2.0).tan(),
            Projection::Orthographic { height } => height,
            // A pixel spans depth / fy at depth, and fy scales with the image's height.
            Projection::Intrinsics(k) => depth * k.height as f32 / k.fy,
            Projection::OrthographicIntrinsics(k) => k.height as f32 / k.fy,
        }
    }
}
