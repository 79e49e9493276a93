//! Renders a scene with every output and lays them side by side, as the README's picture:
//! color, eye depth (near white, far dark), normals, object ids (a color per object) and
//! the coverage mask.
//!
//! `cargo run --release --example outputs_strip -- examples/lecture.toml docs/outputs-strip.png`

use tilelight::{FrameOutputs, Renderer, RendererOptions, View};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, scene_path, out] = &args[..] else {
        return Err("usage: outputs_strip SCENE.toml OUT.png".into());
    };
    let scene = tilelight::scene::load(scene_path.as_ref())?;
    let mut renderer = Renderer::new(&RendererOptions::default())?;
    renderer.set_outputs(FrameOutputs { surface: true, ..FrameOutputs::default() })?;
    let gpu_scene = renderer.upload(&scene)?;
    let view = View { width: 320, height: 240, ..View::of(&scene) };
    let frame = renderer.render(&gpu_scene, &view)?;
    let (w, h) = (frame.width as usize, frame.height as usize);
    let pixels = w * h;
    let hits = || frame.triangle.iter().zip(&frame.eye_depth).filter(|(&t, _)| t != u32::MAX).map(|(_, &d)| d);
    let (near, far) = (hits().fold(f32::MAX, f32::min), hits().fold(0.0, f32::max));
    let objects = scene.triangle_objects();
    let palette = [[230, 159, 0], [86, 180, 233], [0, 158, 115], [240, 228, 66], [0, 114, 178], [213, 94, 0]];
    let panels: [Box<dyn Fn(usize) -> [u8; 3]>; 5] = [
        Box::new(|i| [frame.rgb[3 * i], frame.rgb[3 * i + 1], frame.rgb[3 * i + 2]]),
        Box::new(|i| match frame.triangle[i] {
            u32::MAX => [0; 3],
            _ => [(255.0 * (1.0 - 0.85 * (frame.eye_depth[i] - near) / (far - near))) as u8; 3],
        }),
        Box::new(|i| frame.normal_rgb8(i)),
        Box::new(|i| match frame.triangle[i] {
            u32::MAX => [0; 3],
            t => palette[objects[t as usize] as usize % palette.len()],
        }),
        Box::new(|i| [if frame.triangle[i] == u32::MAX { 0 } else { 255 }; 3]),
    ];
    let gap = 4;
    let width = panels.len() * w + (panels.len() - 1) * gap;
    let mut strip = vec![255u8; 3 * width * h];
    for (k, panel) in panels.iter().enumerate() {
        for i in 0..pixels {
            let (x, y) = (i % w + k * (w + gap), i / w);
            strip[3 * (y * width + x)..3 * (y * width + x) + 3].copy_from_slice(&panel(i));
        }
    }
    image::save_buffer(out, &strip, width as u32, h as u32, image::ColorType::Rgb8)?;
    println!("wrote {out}: color, eye depth {near:.2} to {far:.2}, normals, object ids, mask");
    Ok(())
}
