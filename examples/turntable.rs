//! A turntable through the library API: upload a scene once, then render many views of
//! it, orbiting the camera about the target, and write each frame as a PNG.
//!
//! ```sh
//! cargo run --release --example turntable -- examples/lecture.toml out/ 36 [compute|pipeline|cpu]
//! ```
//!
//! It prints the time of each frame and, for the GPU backends, how many Vulkan objects
//! and memory allocations the renderer had made: after the first frame neither changes
//! (unless a later view queues more large triangles than the tile path's headroom holds,
//! when its buffers grow once).

use std::path::PathBuf;
use std::time::Instant;

use glam::Quat;
use tilelight::Backend;
use tilelight::{Frame, Renderer, RendererOptions, View};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: turntable SCENE.toml OUT_DIR [FRAMES] [BACKEND]";
    let scene_path = PathBuf::from(args.next().ok_or(usage)?);
    let out_dir = PathBuf::from(args.next().ok_or(usage)?);
    let frames: u32 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(36).max(1);
    let backend: Backend = args.next().map(|s| s.parse()).transpose()?.unwrap_or(Backend::Compute);

    let scene = tilelight::scene::load(&scene_path)?;
    let mut renderer = Renderer::new(&RendererOptions { backend, ..RendererOptions::default() })?;
    let gpu_scene = renderer.upload(&scene)?;
    std::fs::create_dir_all(&out_dir)?;

    // The camera circles the target at the scene camera's distance and height.
    let base = View::of(&scene);
    let offset = base.camera.eye - base.camera.target;
    let mut frame = Frame::default();
    for i in 0..frames {
        let angle = i as f32 / frames as f32 * std::f32::consts::TAU;
        let mut view = base;
        view.camera.eye = base.camera.target + Quat::from_rotation_y(angle) * offset;
        let start = Instant::now();
        renderer.render_into(&gpu_scene, &view, &mut frame)?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let path = out_dir.join(format!("frame-{i:04}.png"));
        tilelight::output::write_png(&path, &frame)?;
        match renderer.context() {
            Some(ctx) => println!(
                "{}: {ms:.1} ms ({} Vulkan objects, {} allocations so far)",
                path.display(),
                ctx.objects_created(),
                ctx.memory_allocations()
            ),
            None => println!("{}: {ms:.1} ms", path.display()),
        }
    }
    Ok(())
}
