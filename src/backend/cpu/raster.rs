//! Binning into tiles, then one rayon task per tile: exact edge functions, top-left rule,
//! the alpha cutout, nearest depth with ties to the lower triangle index.

use glam::{DVec3, IVec2, Vec4};
use rayon::prelude::*;

use super::setup::Prim;
use crate::gpu::constants::{NO_TRIANGLE, SUBPIXEL_BITS, TILE_SIZE};
use crate::gpu::structs::ViewConstants;

/// The raster's result for one pixel.
#[derive(Clone, Copy, Debug)]
pub struct Visible {
    pub depth: u32,
    pub triangle: u32,
    pub coverage: u32,
}

/// True when the fixed-point point p is inside edge a → b of a polygon wound positive
/// inside; on the edge only for a top edge (horizontal, interior below) or a left edge.
pub fn inside_edge(a: IVec2, b: IVec2, px: i64, py: i64) -> bool {
    let (dx, dy) = (b.x as i64 - a.x as i64, b.y as i64 - a.y as i64);
    let e = dx * (py - a.y as i64) - dy * (px - a.x as i64);
    let top_left = (dy == 0 && dx > 0) || dy < 0;
    e > 0 || (e == 0 && top_left)
}

/// The fixed-point position of pixel (x, y)'s centre.
pub fn pixel_centre(x: u32, y: u32) -> (i64, i64) {
    let one = 1i64 << SUBPIXEL_BITS;
    (x as i64 * one + one / 2, y as i64 * one + one / 2)
}

pub fn covers(prim: &Prim, px: i64, py: i64) -> bool {
    let n = prim.verts.len();
    (0..n).all(|k| inside_edge(prim.verts[k], prim.verts[(k + 1) % n], px, py))
}

/// The corner weights of the point of a triangle (clip-space corners `clip`) seen at the
/// pixel centre whose NDC is `(x, y, 1)` (`centre`), as the compute raster takes them for
/// the alpha cutout: proportional to the determinants of the centre with each pair of
/// corners' homogeneous (x, y, w), a third each where they sum to 0.
pub fn clip_weights(clip: [Vec4; 3], centre: DVec3) -> DVec3 {
    let [c0, c1, c2] = clip.map(|c| DVec3::new(c.x as f64, c.y as f64, c.w as f64));
    let w = DVec3::new(centre.dot(c1.cross(c2)), centre.dot(c2.cross(c0)), centre.dot(c0.cross(c1)));
    let sum = w.x + w.y + w.z;
    if sum != 0.0 {
        w / sum
    } else {
        DVec3::splat(1.0 / 3.0)
    }
}

/// Whether a triangle's alpha cutout removes its sample at a pixel: (triangle, x, y).
pub type Cut<'a> = &'a (dyn Fn(u32, u32, u32) -> bool + Sync);

/// The nearest hit at every pixel; `cut`, where the scene has alpha cutout, drops the
/// samples it removes (they are neither hit nor counted).
pub fn raster(view: &ViewConstants, prims: &[Option<Prim>], cut: Option<Cut>) -> Vec<Visible> {
    let [width, height] = view.extent;
    let [tiles_x, tiles_y] = view.tiles;
    let mut lists: Vec<Vec<&Prim>> = vec![Vec::new(); (tiles_x * tiles_y) as usize];
    // Last triangle first, so the lists never favour the lower index: the tie-break
    // below decides depth ties, as in the compute raster.
    for prim in prims.iter().rev().flatten() {
        for ty in prim.tile_min.y..=prim.tile_max.y {
            for tx in prim.tile_min.x..=prim.tile_max.x {
                lists[(ty as u32 * tiles_x + tx as u32) as usize].push(prim);
            }
        }
    }

    let tiles: Vec<(u32, Vec<Visible>)> = lists
        .par_iter()
        .enumerate()
        .map(|(tile, list)| {
            let (tx, ty) = (tile as u32 % tiles_x, tile as u32 / tiles_x);
            let mut out = Vec::with_capacity((TILE_SIZE * TILE_SIZE) as usize);
            for y in ty * TILE_SIZE..((ty + 1) * TILE_SIZE).min(height) {
                for x in tx * TILE_SIZE..((tx + 1) * TILE_SIZE).min(width) {
                    out.push(pixel(list, x, y, cut));
                }
            }
            (tile as u32, out)
        })
        .collect();

    let mut vis = vec![Visible { depth: u32::MAX, triangle: NO_TRIANGLE, coverage: 0 }; (width * height) as usize];
    for (tile, pixels) in tiles {
        let (tx, ty) = (tile % tiles_x, tile / tiles_x);
        let mut it = pixels.into_iter();
        for y in ty * TILE_SIZE..((ty + 1) * TILE_SIZE).min(height) {
            for x in tx * TILE_SIZE..((tx + 1) * TILE_SIZE).min(width) {
                vis[(y * width + x) as usize] = it.next().expect("one result per pixel");
            }
        }
    }
    vis
}

fn pixel(list: &[&Prim], x: u32, y: u32, cut: Option<Cut>) -> Visible {
    let (px, py) = pixel_centre(x, y);
    let mut best = Visible { depth: u32::MAX, triangle: NO_TRIANGLE, coverage: 0 };
    for prim in list {
        if !covers(prim, px, py) || cut.is_some_and(|cut| cut(prim.triangle, x, y)) {
            continue;
        }
        best.coverage += 1;
        let depth = prim.depth_at(px, py).max(0.0);
        if depth > 1.0 {
            continue;
        }
        let key = depth.to_bits();
        if key < best.depth || (key == best.depth && prim.triangle < best.triangle) {
            best.depth = key;
            best.triangle = prim.triangle;
        }
    }
    best
}
