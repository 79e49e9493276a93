//! The same edges without and with anti-aliasing, as the README shows them: a scene
//! rendered at 1×1, 2×2 and 4×4 samples a pixel, one region of each enlarged 4× (each
//! pixel drawn as a 4×4 block), side by side.
//!
//! `cargo run --release --example ssaa_edges -- examples/lecture.toml docs/ssaa-edges.png`

use tilelight::{Renderer, RendererOptions, View};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, scene_path, out] = &args[..] else {
        return Err("usage: ssaa_edges SCENE.toml OUT.png".into());
    };
    let scene = tilelight::scene::load(scene_path.as_ref())?;
    let mut renderer = Renderer::new(&RendererOptions::default())?;
    let gpu_scene = renderer.upload(&scene)?;
    let view = View { width: 320, height: 240, ..View::of(&scene) };
    // The region: the chair's armrest against the floor and the floor's far edge.
    let (x0, y0, w, h, zoom) = (40u32, 40u32, 80u32, 60u32, 4u32);
    let samples = [1, 2, 4];
    let gap = 4;
    let width = samples.len() as u32 * w * zoom + (samples.len() as u32 - 1) * gap;
    let mut strip = image::RgbImage::from_pixel(width, h * zoom, image::Rgb([255, 255, 255]));
    for (k, &n) in samples.iter().enumerate() {
        renderer.set_ssaa(n)?;
        let frame = renderer.render(&gpu_scene, &view)?;
        for y in 0..h * zoom {
            for x in 0..w * zoom {
                let pixel = frame.pixel(x0 + x / zoom, y0 + y / zoom);
                strip.put_pixel(k as u32 * (w * zoom + gap) + x, y, image::Rgb(pixel));
            }
        }
    }
    strip.save(out)?;
    println!("wrote {out}: {samples:?} samples a pixel along each axis");
    Ok(())
}
