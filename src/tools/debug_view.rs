//! Debug views of the rasterizer, for people who study or benchmark it: how many
//! triangles setup bins to each screen tile, how many primitives cover each pixel centre
//! (overdraw), and which triangle is visible where. Each is an RGB image of the view's
//! size; the two heat maps carry a legend strip below the image.

use plotters::backend::BitMapBackend;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;

use crate::error::{Error, Result};
use crate::gpu::constants::{NO_TRIANGLE, TILE_SIZE};
use crate::gpu::frame::Frame;

/// Which debug view.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum DebugView {
    /// Triangles binned per 16×16 tile (setup's tile rectangles), as a heat map.
    Tiles,
    /// Primitives covering each pixel centre, before the depth test, as a heat map.
    Overdraw,
    /// Each visible triangle in a random but stable color (from its id).
    Triangles,
}

/// Height of the legend strip under a heat map, in pixels.
pub const LEGEND_HEIGHT: u32 = 40;

/// A color for triangle `id` that does not change between runs: its bits mixed
/// (splitmix64's finalizer), mapped to bright colors; black for the background.
pub fn triangle_color(id: u32) -> [u8; 3] {
    if id == NO_TRIANGLE {
        return [0; 3];
    }
    let mut z = (id as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    [0, 8, 16].map(|shift| 64 + ((z >> shift) & 0xFF) as u8 % 192)
}

/// Each pixel's visible triangle in its [`triangle_color`].
pub fn triangles(frame: &Frame) -> image::RgbImage {
    let rgb: Vec<u8> = frame.triangle.iter().flat_map(|&t| triangle_color(t)).collect();
    image::RgbImage::from_raw(frame.width, frame.height, rgb).expect("three bytes a pixel")
}

/// The overdraw heat map: `Frame::coverage` per pixel (the frame must have counted it:
/// [`Error::Misuse`] otherwise).
pub fn overdraw(frame: &Frame) -> Result<image::RgbImage> {
    if frame.coverage.len() != frame.triangle.len() {
        return Err(Error::Misuse(
            "the frame has no coverage counts (the renderer was not asked for them: `Renderer::set_count_coverage`)"
                .into(),
        ));
    }
    heat_map(
        frame.width,
        frame.height,
        |x, y| frame.coverage[(y * frame.width + x) as usize],
        "primitives covering the pixel centre",
    )
}

/// The tile heat map: `counts` per tile of `tiles` (x, y), each tile's count over its
/// pixels; `frame` gives the size, which the tiles must cover ([`Error::Misuse`] otherwise).
pub fn tiles(frame: &Frame, counts: &[u32], tiles: [u32; 2]) -> Result<image::RgbImage> {
    let fits = tiles[0] * TILE_SIZE >= frame.width && tiles[1] * TILE_SIZE >= frame.height;
    if !fits || counts.len() != (tiles[0] * tiles[1]) as usize {
        return Err(Error::Misuse(format!(
            "{} tile counts for {}x{} tiles do not cover a {}x{} frame",
            counts.len(),
            tiles[0],
            tiles[1],
            frame.width,
            frame.height
        )));
    }
    heat_map(
        frame.width,
        frame.height,
        |x, y| counts[((y / TILE_SIZE) * tiles[0] + x / TILE_SIZE) as usize],
        "triangles binned to the 16x16 tile",
    )
}

/// `value(x, y)` through the viridis map from 0 to the largest value, with a legend strip
/// under the image: the color bar, its ends and middle labelled, and what is counted.
fn heat_map(width: u32, height: u32, value: impl Fn(u32, u32) -> u32, what: &str) -> Result<image::RgbImage> {
    let max = (0..height).flat_map(|y| (0..width).map(move |x| (x, y))).map(|(x, y)| value(x, y)).max().unwrap_or(0);
    let color = |v: u32| {
        let c: RGBColor = ViridisRGB.get_color_normalized(v as f32, 0.0, max.max(1) as f32);
        [c.0, c.1, c.2]
    };
    let mut rgb = vec![255u8; (3 * width * (height + LEGEND_HEIGHT)) as usize];
    for y in 0..height {
        for x in 0..width {
            let i = 3 * (y * width + x) as usize;
            rgb[i..i + 3].copy_from_slice(&color(value(x, y)));
        }
    }
    crate::tools::font::register().map_err(Error::Internal)?;
    {
        let backend = BitMapBackend::with_buffer(&mut rgb, (width, height + LEGEND_HEIGHT));
        let root = backend.into_drawing_area();
        let fail = |e: DrawingAreaErrorKind<_>| Error::Internal(format!("legend: {e}"));
        let (bar_w, bar_y) = (width.saturating_sub(12).max(1) as i32, height as i32 + 4);
        for x in 0..bar_w {
            let v = (x as f64 / (bar_w - 1).max(1) as f64 * max as f64).round() as u32;
            let [r, g, b] = color(v);
            root.draw(&Rectangle::new([(6 + x, bar_y), (7 + x, bar_y + 12)], RGBColor(r, g, b).filled()))
                .map_err(fail)?;
        }
        // Under the bar: 0 at its left end, the largest value at its right, what is
        // counted in the middle (where the image is wide enough for it).
        let font = ("sans-serif", 12).into_font().color(&BLACK);
        let text_y = bar_y + 14;
        let max_label = max.to_string();
        root.draw(&Text::new("0".to_string(), (6, text_y), font.clone())).map_err(fail)?;
        let right = (width as i32 - 6 - 7 * max_label.len() as i32).max(14);
        root.draw(&Text::new(max_label, (right, text_y), font.clone())).map_err(fail)?;
        if width >= 7 * what.len() as u32 + 80 {
            let x = width as i32 / 2 - 3 * what.len() as i32;
            root.draw(&Text::new(what.to_string(), (x, text_y), font.clone())).map_err(fail)?;
        }
        root.present().map_err(fail)?;
    }
    Ok(image::RgbImage::from_raw(width, height + LEGEND_HEIGHT, rgb).expect("three bytes a pixel"))
}
