//! The benchmark suite: every scene is generated in code (nothing is downloaded), and
//! each is built only when its [`SuiteEntry::build`] is called, one at a time, because
//! the largest holds ten million triangles.
//!
//! | group | what it stresses |
//! | --- | --- |
//! | `lecture` | the example scene of `examples/lecture.toml`, 800×600, its shadows off |
//! | `medium` | ~500 k triangles of 10–100 px each, 8 point and spot lights, 1920×1080; `medium-ssaa-2`, the same with 2×2 samples a pixel, `medium-shadows`, the same with shadows from every light (both compute and cpu), and `textured`, the same with every object textured (256 textures of 256² to 2048², generated) |
//! | `micro` | ~2.2 M triangles of about one pixel, filling the whole 1920×1080 screen |
//! | `large` | 40 triangles, each covering a large part of the 1920×1080 screen |
//! | `coverage` | the frame of a dataset render: one 64 512-triangle sphere covering 5, 25 or 60 % of a 1024² image (`coverage-5` …), and `empty`, nothing in view; an ambient and a point light |
//! | `many-lights` | the `medium` geometry with 1 to 1024 point and spot lights that share one total intensity, so that every light reaches nearly every pixel: the worst case of culling |
//! | `many-lamps` | a field of 144 objects under 8 to 4096 lamps of fixed intensity, each with a range of a few object sizes, 1920×1080: the scenes of tiled and clustered shading |
//! | `scaling-triangles` | one grid of spheres, 10 k to 10 M triangles, 1920×1080 |
//! | `scaling-pixels` | the `medium` layout at ~100 k triangles, 256×256 to 3840×2160 |
//!
//! This module is the table: [`standard`] names the scenes, their groups and sizes.
//! `scenes.rs` holds the generators, each public and taking its sizes as parameters, so a
//! size is easy to tune; random choices come from a fixed-seed [`Lcg`], so every build of
//! a scene is bit-identical. `shapes.rs` holds the shapes they are made of, on top of
//! [`Mesh`](crate::scene::Mesh)'s own.

mod scenes;
mod shapes;

use super::budget::SceneSize;
use crate::scene::Scene;
pub use scenes::{
    coverage, field, lamp_field_params, large, large_with, lecture, many_lamps, medium, medium_shadows, micro,
    micro_grid, scaling_pixels, scaling_triangles, scaling_triangles_count, textured, FieldParams, Lcg,
    COVERAGE_FOV_DEG, COVERAGE_SIZE, COVERAGE_SPHERE, FIELD_COLS, FIELD_DISTANCE, FIELD_INTENSITY_PER_AREA,
    FIELD_MAX_STACK, FIELD_PITCH_DEG, FIELD_ROWS, FIELD_SPACING, LAMP_FIELD, LAMP_HEIGHTS, LAMP_INTENSITY, LAMP_RANGE,
    LAMP_TRIANGLES, LARGE_QUADS, LARGE_SINGLES, MICRO_GRID, SCALING_GRID,
};
use scenes::{LARGE_LIGHTS, LECTURE_LIGHTS, LECTURE_TRIANGLES, MICRO_LIGHTS, SCALING_TRIANGLES_LIGHTS};
pub use shapes::{
    append_box, append_cube_sphere, append_translated, box_triangles, sphere_tessellation, sphere_triangles,
};

/// One scene of the suite: its name, its group (for plots and for the predictions of
/// [`budget`](super::budget)), its size, and how to build it.
pub struct SuiteEntry {
    pub name: String,
    pub group: &'static str,
    /// The scene's triangle count, known without building it (exact for every
    /// generated scene).
    pub triangles_hint: u64,
    /// Samples a pixel along each axis (SSAA) the scene is rendered with.
    pub ssaa: u32,
    /// Its triangles, image size, SSAA and lights, known without building it (exact).
    pub size: SceneSize,
    build: Box<dyn Fn() -> crate::Result<Scene> + Send + Sync>,
}

impl SuiteEntry {
    /// An entry of `triangles_hint` triangles (exact), `width × height` pixels and
    /// `lights` lights.
    pub fn new(
        name: impl Into<String>,
        group: &'static str,
        triangles_hint: u64,
        (width, height, lights): (u32, u32, u32),
        build: impl Fn() -> crate::Result<Scene> + Send + Sync + 'static,
    ) -> SuiteEntry {
        let size = SceneSize::new(triangles_hint, width, height, 1, lights);
        SuiteEntry { name: name.into(), group, triangles_hint, ssaa: 1, size, build: Box::new(build) }
    }

    /// The same entry rendered with `n` × `n` samples a pixel.
    pub fn with_ssaa(self, n: u32) -> SuiteEntry {
        SuiteEntry { ssaa: n, size: SceneSize { ssaa: n, ..self.size }, ..self }
    }

    /// Generates the scene (for the largest entries this takes a moment and ~300 MB).
    pub fn build(&self) -> crate::Result<Scene> {
        (self.build)()
    }
}

impl std::fmt::Debug for SuiteEntry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SuiteEntry")
            .field("name", &self.name)
            .field("group", &self.group)
            .field("triangles_hint", &self.triangles_hint)
            .finish_non_exhaustive()
    }
}

/// Shares of the image, in percent, that the `coverage` group's sphere covers.
pub const COVERAGE_SHARES: [u32; 3] = [5, 25, 60];
/// Lights of the `coverage` scenes: an ambient and a point light.
pub const COVERAGE_LIGHTS: u32 = 2;
/// Lamp counts of the `many-lamps` group (whose scenes add an ambient and a directional light).
pub const MANY_LAMPS: [u32; 5] = [8, 64, 256, 1024, 4096];

/// Light counts of the `many-lights` group.
pub const MANY_LIGHTS: [u32; 5] = [1, 8, 64, 256, 1024];
/// Triangle counts of the `scaling-triangles` group.
pub const SCALING_TRIANGLES: [u64; 5] = [10_000, 100_000, 1_000_000, 3_000_000, 10_000_000];
/// Image sizes of the `scaling-pixels` group.
pub const SCALING_PIXELS: [(u32, u32); 5] = [(256, 256), (512, 512), (1024, 768), (1920, 1080), (3840, 2160)];
/// Triangles of the `medium` and `many-lights` scenes.
pub const MEDIUM_TRIANGLES: u64 = 500_000;
/// Triangles of the `scaling-pixels` scenes.
pub const SCALING_PIXELS_TRIANGLES: u64 = 100_000;
/// Point and spot lights of the `medium` and `scaling-pixels` scenes.
pub const MEDIUM_LIGHTS: u32 = 8;

/// The standard suite, in a fixed order. Nothing is generated until an entry's
/// [`SuiteEntry::build`] is called.
pub fn standard() -> Vec<SuiteEntry> {
    const HD: (u32, u32) = (1920, 1080);
    let medium_triangles = FieldParams::medium(MEDIUM_LIGHTS).triangle_count();
    let mut entries = vec![
        SuiteEntry::new("lecture", "lecture", LECTURE_TRIANGLES, (800, 600, LECTURE_LIGHTS), lecture),
        SuiteEntry::new("medium", "medium", medium_triangles, (HD.0, HD.1, MEDIUM_LIGHTS), || {
            Ok(medium(MEDIUM_LIGHTS))
        }),
        SuiteEntry::new("medium-ssaa-2", "medium", medium_triangles, (HD.0, HD.1, MEDIUM_LIGHTS), || {
            Ok(medium(MEDIUM_LIGHTS))
        })
        .with_ssaa(2),
        SuiteEntry::new("medium-shadows", "medium", medium_triangles, (HD.0, HD.1, MEDIUM_LIGHTS), || {
            Ok(medium_shadows())
        }),
        SuiteEntry::new("textured", "medium", medium_triangles, (HD.0, HD.1, MEDIUM_LIGHTS), || Ok(textured())),
        SuiteEntry::new(
            "micro",
            "micro",
            2 * MICRO_GRID.0 as u64 * MICRO_GRID.1 as u64,
            (HD.0, HD.1, MICRO_LIGHTS),
            || Ok(micro()),
        ),
        SuiteEntry::new(
            "large",
            "large",
            LARGE_QUADS as u64 * 2 + LARGE_SINGLES as u64,
            (HD.0, HD.1, LARGE_LIGHTS),
            || Ok(large()),
        ),
        SuiteEntry::new(
            "empty",
            "coverage",
            coverage_triangles(),
            (COVERAGE_SIZE, COVERAGE_SIZE, COVERAGE_LIGHTS),
            || Ok(coverage(0.0)),
        ),
    ];
    for share in COVERAGE_SHARES {
        entries.push(SuiteEntry::new(
            format!("coverage-{share}"),
            "coverage",
            coverage_triangles(),
            (COVERAGE_SIZE, COVERAGE_SIZE, COVERAGE_LIGHTS),
            move || Ok(coverage(share as f32 / 100.0)),
        ));
    }
    for lights in MANY_LIGHTS {
        entries.push(SuiteEntry::new(
            format!("many-lights-{lights}"),
            "many-lights",
            FieldParams::medium(lights).triangle_count(),
            (HD.0, HD.1, lights),
            move || Ok(medium(lights)),
        ));
    }
    for lamps in MANY_LAMPS {
        entries.push(SuiteEntry::new(
            format!("many-lamps-{lamps}"),
            "many-lamps",
            lamp_field_params().triangle_count(),
            (HD.0, HD.1, lamps + 2),
            move || Ok(many_lamps(lamps)),
        ));
    }
    for n in SCALING_TRIANGLES {
        entries.push(SuiteEntry::new(
            format!("scaling-tris-{n}"),
            "scaling-triangles",
            scaling_triangles_count(n),
            (HD.0, HD.1, SCALING_TRIANGLES_LIGHTS),
            move || Ok(scaling_triangles(n)),
        ));
    }
    for (w, h) in SCALING_PIXELS {
        entries.push(SuiteEntry::new(
            format!("scaling-px-{w}x{h}"),
            "scaling-pixels",
            FieldParams::scaling_pixels(w, h).triangle_count(),
            (w, h, MEDIUM_LIGHTS),
            move || Ok(scaling_pixels(w, h)),
        ));
    }
    entries
}

/// Triangles of the `coverage` scenes' sphere.
fn coverage_triangles() -> u64 {
    sphere_triangles(COVERAGE_SPHERE.0, COVERAGE_SPHERE.1)
}

#[cfg(test)]
thread_local! {
    /// Scenes generated on this thread, so a test can tell that `standard()` builds none.
    static GENERATED: std::cell::Cell<u32> = const { std::cell::Cell::new(0) };
}

#[inline]
fn note_generated() {
    #[cfg(test)]
    GENERATED.with(|g| g.set(g.get() + 1));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn generated() -> u32 {
        GENERATED.with(|g| g.get())
    }

    pub(super) fn within(actual: u64, target: u64, tolerance: f64) -> bool {
        (actual as f64 - target as f64).abs() <= tolerance * target as f64
    }

    #[test]
    fn names_groups_and_order() {
        let entries = standard();
        let names: Vec<&str> = entries.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "lecture",
                "medium",
                "medium-ssaa-2",
                "medium-shadows",
                "textured",
                "micro",
                "large",
                "empty",
                "coverage-5",
                "coverage-25",
                "coverage-60",
                "many-lights-1",
                "many-lights-8",
                "many-lights-64",
                "many-lights-256",
                "many-lights-1024",
                "many-lamps-8",
                "many-lamps-64",
                "many-lamps-256",
                "many-lamps-1024",
                "many-lamps-4096",
                "scaling-tris-10000",
                "scaling-tris-100000",
                "scaling-tris-1000000",
                "scaling-tris-3000000",
                "scaling-tris-10000000",
                "scaling-px-256x256",
                "scaling-px-512x512",
                "scaling-px-1024x768",
                "scaling-px-1920x1080",
                "scaling-px-3840x2160",
            ]
        );
        for e in &entries {
            let expected = match e.name.as_str() {
                n if n.starts_with("many-lights-") => "many-lights",
                n if n.starts_with("many-lamps-") => "many-lamps",
                n if n.starts_with("coverage-") || n == "empty" => "coverage",
                n if n.starts_with("scaling-tris-") => "scaling-triangles",
                n if n.starts_with("scaling-px-") => "scaling-pixels",
                "medium-ssaa-2" | "medium-shadows" | "textured" => "medium",
                n => n,
            };
            assert_eq!(e.group, expected, "{}", e.name);
            assert_eq!(e.ssaa, if e.name == "medium-ssaa-2" { 2 } else { 1 }, "{}", e.name);
        }
    }

    #[test]
    fn standard_builds_nothing_until_asked() {
        let before = generated();
        let entries = standard();
        assert_eq!(generated(), before, "standard() generated a scene");
        let large = entries.iter().find(|e| e.name == "large").unwrap();
        let scene = large.build().unwrap();
        assert_eq!(generated(), before + 1);
        assert_eq!(scene.triangle_count() as u64, large.triangles_hint);
    }

    /// Every entry's size is the built scene's, checked on each group's smallest scene
    /// (the others come from the same parameters) and on `micro`'s generator at a smaller
    /// grid (the same lights and image).
    #[test]
    fn sizes_are_those_of_the_built_scenes() {
        let entries = standard();
        let size_of = |scene: &Scene, ssaa: u32| {
            SceneSize::new(scene.triangle_count() as u64, scene.width, scene.height, ssaa, scene.lights.len() as u32)
        };
        for name in ["lecture", "large", "many-lights-1", "scaling-tris-10000", "scaling-px-256x256"] {
            let e = entries.iter().find(|e| e.name == name).unwrap();
            assert_eq!(e.size, size_of(&e.build().unwrap(), 1), "{name}");
        }
        let micro = entries.iter().find(|e| e.name == "micro").unwrap();
        let small = micro_grid(64, 36);
        assert_eq!(
            (micro.size.width, micro.size.height, micro.size.lights),
            (small.width, small.height, small.lights.len() as u32)
        );
        let ssaa = entries.iter().find(|e| e.name == "medium-ssaa-2").unwrap();
        assert_eq!((ssaa.size.ssaa, ssaa.size.samples()), (2, 4 * 1920 * 1080));
        for e in &entries {
            assert_eq!(e.size.triangles, e.triangles_hint, "{}", e.name);
            assert_eq!(e.size.ssaa, e.ssaa, "{}", e.name);
        }
    }

    #[test]
    fn triangle_hints_are_near_their_targets() {
        for e in standard() {
            let target = match e.group {
                "medium" | "many-lights" => MEDIUM_TRIANGLES,
                "many-lamps" => LAMP_TRIANGLES,
                "coverage" => 64_512,
                "micro" => 2_000_000,
                "scaling-pixels" => SCALING_PIXELS_TRIANGLES,
                "scaling-triangles" => e.name["scaling-tris-".len()..].parse().unwrap(),
                _ => continue,
            };
            let tolerance = if e.group == "micro" { 0.15 } else { 0.05 };
            assert!(within(e.triangles_hint, target, tolerance), "{}: {} vs {target}", e.name, e.triangles_hint);
        }
        for n in SCALING_TRIANGLES {
            assert!(within(scaling_triangles_count(n), n, 0.05), "{n}: {}", scaling_triangles_count(n));
        }
    }
}
