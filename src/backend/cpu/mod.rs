//! The CPU reference backend: the compute path's algorithm written again in Rust, with
//! no Vulkan at all, parallel over triangles and tiles with rayon.
//!
//! It repeats the geometry bit for bit (the same f32 operations in the same order, the
//! same fixed-point snapping, 64-bit edge functions, top-left rule, near-plane and
//! guard-band clipping, depth plane and tie-break), so its triangle ids must equal the
//! compute backend's at every pixel. Shading is done in f64 from the lighting spec, so
//! its colors are a reference for the GPU's f32 ones. It is also the fallback on
//! machines without a Vulkan driver (`--backend cpu`).

mod raster;
mod setup;
mod shade;
mod shadow;
mod surface;
mod texture;

use glam::{Mat3, Vec3, Vec4};
use rayon::prelude::*;

use crate::gpu::constants::NO_TRIANGLE;
use crate::gpu::frame::{Frame, FrameOutputs, FrameStats};
use crate::gpu::pack::FlatScene;
use crate::gpu::planes::{self, Resolve};
use crate::gpu::structs::{ShadowLayer, ViewConstants};
use crate::scene::{normal_matrix, Scene, View};

/// A vertex after the transform: clip position (f32, as the GPU computes it), world
/// position and unit world normal.
#[derive(Clone, Copy, Debug)]
pub struct Transformed {
    pub clip: Vec4,
    pub world: Vec3,
    pub normal: Vec3,
}

/// m · (p, 1), column by column in a fixed order with no fused multiply-add.
pub fn transform_point(m: &glam::Mat4, p: Vec3) -> Vec4 {
    let [c0, c1, c2, c3] = [m.x_axis, m.y_axis, m.z_axis, m.w_axis];
    let add = |a: Vec4, b: Vec4| Vec4::new(a.x + b.x, a.y + b.y, a.z + b.z, a.w + b.w);
    let mul = |a: Vec4, s: f32| Vec4::new(a.x * s, a.y * s, a.z * s, a.w * s);
    add(add(add(mul(c0, p.x), mul(c1, p.y)), mul(c2, p.z)), c3)
}

/// Whether triangle `t` belongs to an object that culls its back faces.
fn culls(scene: &Scene, flat: &FlatScene, t: usize) -> bool {
    scene.objects[flat.vertices[flat.indices[3 * t] as usize].object as usize].cull_back_faces
}

/// Every vertex to clip and world space, as the compute transform pass does.
fn transform(scene: &Scene, flat: &FlatScene, view: &ViewConstants) -> Vec<Transformed> {
    let view_proj = glam::Mat4::from_cols_array_2d(&view.view_proj);
    let normal_matrices: Vec<Mat3> = scene.objects.iter().map(|o| normal_matrix(o.model)).collect();
    flat.vertices
        .par_iter()
        .map(|v| {
            let object = &scene.objects[v.object as usize];
            let world = transform_point(&object.model, Vec3::from(v.position));
            Transformed {
                clip: transform_point(&view_proj, world.truncate()),
                world: world.truncate(),
                normal: (normal_matrices[v.object as usize] * Vec3::from(v.normal)).normalize_or_zero(),
            }
        })
        .collect()
}

/// A scene prepared for the CPU backend: flattened once, as the GPU backends upload it.
pub struct CpuScene {
    scene: Scene,
    flat: FlatScene,
    /// What shadow rays are tested against, for a scene whose lights cast shadows.
    occluders: Option<shadow::Occluders>,
    /// The shadow maps whose texels set where shadow rays leave from.
    pub shadows: crate::gpu::shadow::ShadowPlan,
    /// Texture coordinates, vertex colours and textures.
    surfaces: texture::Surfaces,
}

impl CpuScene {
    pub fn new(scene: &Scene) -> CpuScene {
        let mut flat = crate::gpu::pack::flatten(scene);
        // The mip chains move to the cpu's surfaces (the table and the maps stay).
        let chains = std::mem::take(&mut flat.textures.chains);
        CpuScene {
            occluders: shadow::Occluders::new(scene, &flat),
            shadows: crate::gpu::shadow::ShadowPlan::new(scene),
            surfaces: texture::Surfaces::new(scene, &flat, chains),
            flat,
            scene: scene.clone(),
        }
    }

    pub fn triangle_count(&self) -> usize {
        self.flat.triangle_count()
    }

    /// The scene it was prepared from.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
}

/// Renders `scene` at its own camera and size on the CPU.
pub fn render(scene: &Scene) -> Frame {
    let mut frame = Frame::default();
    render_view(&CpuScene::new(scene), &View::of(scene), &mut frame);
    frame
}

/// Renders `view` of a prepared scene into `frame`. Never fails: there is no device to lose.
pub fn render_view(prepared: &CpuScene, view: &View, frame: &mut Frame) {
    render_view_with(prepared, view, FrameOutputs::default(), frame)
}

/// [`render_view_with`] at `ssaa` × `ssaa` samples a pixel: the view rendered at `ssaa`
/// times its size, then each pixel's samples box-filtered in linear color (f64) and
/// quantized, each plane resolved by its rule (the mean in f64, or the centre sample),
/// and the rest taken from the sample nearest the pixel centre, as the compute backend's
/// resolve pass does.
pub fn render_view_ssaa(prepared: &CpuScene, view: &View, outputs: FrameOutputs, ssaa: u32, frame: &mut Frame) {
    if ssaa <= 1 {
        return render_view_with(prepared, view, outputs, frame);
    }
    let n = ssaa as usize;
    let samples = View { width: view.width * ssaa, height: view.height * ssaa, ..*view };
    let mut s = Frame::default();
    // The shadow maps are fitted to the image's pixels, as the compute backend fits them.
    let layers = prepared.shadows.fit(view);
    render_samples(prepared, &samples, &layers, outputs.with(planes::HDR), &mut s);
    let (w, h, sw) = (view.width as usize, view.height as usize, samples.width as usize);
    let pixels = w * h;
    let centre = |p: usize| (p / w * n + n / 2) * sw + p % w * n + n / 2;
    // Component `k` of a plane of `channels` floats a pixel, at image pixel `p`: the mean
    // of its samples.
    let mean = |plane: &[f32], channels: usize, p: usize, k: usize| {
        let (x, y) = (p % w * n, p / w * n);
        let sum: f64 = (0..n * n).map(|i| plane[channels * ((y + i / n) * sw + x + i % n) + k] as f64).sum();
        sum / (n * n) as f64
    };
    frame.width = view.width;
    frame.height = view.height;
    let hdr = s.plane(planes::HDR);
    let means: Vec<f64> = (0..3 * pixels).into_par_iter().map(|i| mean(hdr, 3, i / 3, i % 3)).collect();
    frame.rgb = means.iter().map(|&c| crate::gpu::frame::quantize_channel(c, outputs.srgb)).collect();
    frame.srgb = outputs.srgb;
    frame.size_planes(FrameOutputs::default(), 0);
    for id in outputs.planes.iter() {
        let (samples, c) = (s.plane(id), id.plane().channels as usize);
        frame.planes[id.index()] = match id.plane().resolve {
            Resolve::Mean => (0..c * pixels).into_par_iter().map(|i| mean(samples, c, i / c, i % c) as f32).collect(),
            Resolve::Centre => (0..c * pixels).map(|i| samples[c * centre(i / c) + i % c]).collect(),
        };
    }
    frame.triangle = (0..pixels).map(|p| s.triangle[centre(p)]).collect();
    frame.depth = (0..pixels).map(|p| s.depth[centre(p)]).collect();
    frame.coverage = (0..pixels).map(|p| s.coverage[centre(p)]).collect();
    let surface = outputs.surface;
    frame.eye_depth = if surface { (0..pixels).map(|p| s.eye_depth[centre(p)]).collect() } else { Vec::new() };
    frame.normals =
        if surface { (0..3 * pixels).map(|i| s.normals[3 * centre(i / 3) + i % 3]).collect() } else { Vec::new() };
    frame.timings = s.timings;
    frame.stats = s.stats;
}

/// [`render_view`], making `outputs` too.
pub fn render_view_with(prepared: &CpuScene, view: &View, outputs: FrameOutputs, frame: &mut Frame) {
    render_samples(prepared, view, &prepared.shadows.fit(view), outputs, frame)
}

/// [`render_view_with`] with the shadow maps `layers` fitted to the view (the image's
/// view, where `view` is its samples').
fn render_samples(prepared: &CpuScene, view: &View, layers: &[ShadowLayer], outputs: FrameOutputs, frame: &mut Frame) {
    let (scene, flat) = (&prepared.scene, &prepared.flat);
    let mut clock = std::time::Instant::now();
    frame.timings.clear();
    let mut lap = |label: &'static str| {
        let now = std::time::Instant::now();
        frame.timings.push((label, (now - clock).as_secs_f64() * 1e3));
        clock = now;
    };
    let constants = ViewConstants::new(view);
    let vertices = transform(scene, flat, &constants);
    lap("transform");

    let prims = setup_all(scene, flat, &constants, &vertices);
    lap("setup");
    let surfaces = &prepared.surfaces;
    let cut = |t: u32, x: u32, y: u32| {
        let corners = [0, 1, 2].map(|k| flat.indices[3 * t as usize + k] as usize);
        let [width, height] = constants.extent.map(|v| v as f64);
        let centre = glam::DVec3::new((x as f64 + 0.5) / width * 2.0 - 1.0, 1.0 - (y as f64 + 0.5) / height * 2.0, 1.0);
        surfaces.cut_out(t as usize, corners, raster::clip_weights(corners.map(|i| vertices[i].clip), centre))
    };
    let vis = raster::raster(&constants, &prims, surfaces.has_cutout().then_some(&cut));
    lap("raster");
    let shadows = prepared.occluders.as_ref().map(|occluders| shadow::Shadows {
        occluders,
        surfaces,
        indices: &flat.indices,
        plan: &prepared.shadows,
        layers,
        depth: crate::gpu::shadow::ViewDepth::of(view),
    });
    let shaded = shade::shade(scene, &constants, flat, &prepared.surfaces, &vertices, &vis, outputs, shadows.as_ref());
    lap("shade");
    frame.width = view.width;
    frame.height = view.height;
    frame.rgb = shaded.rgb;
    frame.srgb = outputs.srgb;
    frame.eye_depth = shaded.eye_depth;
    frame.normals = shaded.normals;
    frame.planes = shaded.planes;
    frame.triangle.clear();
    frame.triangle.extend(vis.iter().map(|v| v.triangle));
    frame.depth.clear();
    frame.depth.extend(vis.iter().map(|v| if v.triangle == NO_TRIANGLE { 1.0 } else { f32::from_bits(v.depth) }));
    frame.coverage.clear();
    frame.coverage.extend(vis.iter().map(|v| v.coverage));
    frame.stats = FrameStats::default();
}

/// Per screen tile (`TILE_SIZE` pixels square, row-major), how many primitives setup bins
/// to it: the triangles (clipped and snapped, culled ones left out) whose tile rectangle
/// covers the tile. The setup is the compute path's bit for bit, so the rectangles are
/// the ones its tile path and small path use.
pub fn tile_counts(prepared: &CpuScene, view: &View) -> (Vec<u32>, [u32; 2]) {
    let (scene, flat) = (&prepared.scene, &prepared.flat);
    let constants = ViewConstants::new(view);
    let vertices = transform(scene, flat, &constants);
    let [tiles_x, tiles_y] = constants.tiles;
    let mut counts = vec![0u32; (tiles_x * tiles_y) as usize];
    for prim in setup_all(scene, flat, &constants, &vertices).iter().flatten() {
        for ty in prim.tile_min.y..=prim.tile_max.y {
            for tx in prim.tile_min.x..=prim.tile_max.x {
                counts[(ty as u32 * tiles_x + tx as u32) as usize] += 1;
            }
        }
    }
    (counts, constants.tiles)
}

/// Every triangle through setup (clip, snap, wind, cull), in parallel: `None` where culled.
fn setup_all(
    scene: &Scene,
    flat: &FlatScene,
    constants: &ViewConstants,
    vertices: &[Transformed],
) -> Vec<Option<setup::Prim>> {
    (0..flat.triangle_count())
        .into_par_iter()
        .map(|t| {
            let c = [0, 1, 2].map(|k| vertices[flat.indices[3 * t + k] as usize].clip);
            setup::setup(constants, c, t as u32, culls(scene, flat, t))
        })
        .collect()
}

/// What the CPU rasterizer sees of one triangle at one pixel centre.
#[derive(Clone, Copy, Debug)]
pub struct Probe {
    pub triangle: u32,
    pub covered: bool,
    /// Distance in pixels from the pixel centre to the nearest edge (segment) of the
    /// snapped, clipped polygon; 0 when the centre lies exactly on an edge.
    pub edge_distance: f64,
    /// NDC depth of the triangle's plane at the centre.
    pub depth: f32,
}

/// Every triangle binned to the tile of pixel (x, y), as the CPU rasterizer sees it
/// there. For explaining differences between backends: which triangles are within
/// rounding distance of the pixel centre, and which are tied in depth.
pub fn probe(scene: &Scene, x: u32, y: u32) -> Vec<Probe> {
    let flat = crate::gpu::pack::flatten(scene);
    let view = ViewConstants::new(&View::of(scene));
    let vertices = transform(scene, &flat, &view);
    let (px, py) = raster::pixel_centre(x, y);
    setup_all(scene, &flat, &view, &vertices)
        .into_iter()
        .flatten()
        .filter(|p| {
            let (tx, ty) =
                ((x / crate::gpu::constants::TILE_SIZE) as i32, (y / crate::gpu::constants::TILE_SIZE) as i32);
            (p.tile_min.x..=p.tile_max.x).contains(&tx) && (p.tile_min.y..=p.tile_max.y).contains(&ty)
        })
        .map(|p| {
            let n = p.verts.len();
            let edge_distance = (0..n)
                .map(|k| {
                    let (a, b) = (p.verts[k].as_dvec2(), p.verts[(k + 1) % n].as_dvec2());
                    let c = glam::DVec2::new(px as f64, py as f64);
                    let t = ((c - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                    (a + t * (b - a)).distance(c) / (1u32 << crate::gpu::constants::SUBPIXEL_BITS) as f64
                })
                .fold(f64::INFINITY, f64::min);
            Probe {
                triangle: p.triangle,
                covered: raster::covers(&p, px, py),
                edge_distance,
                depth: p.depth_at(px, py),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transform_point_sums_columns_in_order_without_fusing() {
        // Values whose products and sums all round, so another order or a fused
        // multiply-add would change the bits.
        let m = glam::Mat4::from_cols_array(&[
            0.1,
            1.0 / 3.0,
            0.7,
            0.0,
            1.1,
            0.3,
            2.0 / 3.0,
            0.0,
            0.9,
            1.7,
            0.2,
            0.0,
            0.013,
            7.1,
            0.37,
            1.0,
        ]);
        let p = Vec3::new(0.3, -1.9, 2.2);
        let row = |r: usize| {
            let c = |k: usize| m.col(k)[r];
            ((c(0) * p.x + c(1) * p.y) + c(2) * p.z) + c(3)
        };
        let got = transform_point(&m, p);
        for r in 0..4 {
            assert_eq!(got[r].to_bits(), row(r).to_bits(), "row {r}");
        }
    }
}
