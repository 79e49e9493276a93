//! Debug views of the rasterizer (`--debug-view tiles|overdraw|triangles`), checked
//! against counts that the geometry gives: overlapping screen rectangles whose edges lie
//! between pixel centres and between tiles.

mod common;

use std::process::Command;

use common::*;
use glam::{Mat4, Vec3};
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use tilelight::debug_view::{self, LEGEND_HEIGHT};
use tilelight::scene::{Object, Scene};
use tilelight::Backend;

const W: u32 = 64;
const H: u32 = 48;
/// Screen rectangles [x0, x1) × [y0, y1) in pixels; no edge on a multiple of 16 (a tile
/// boundary) and none through a pixel centre.
const RECTS: [[u32; 4]; 3] = [[8, 8, 40, 40], [24, 17, 56, 44], [28, 20, 36, 28]];

/// Each rectangle as a quad of two triangles at z = 0 (the default camera at z = 5).
fn rects_scene() -> Scene {
    let half_y = 5.0 * (22.5f64).to_radians().tan();
    let half_x = half_y * W as f64 / H as f64;
    let mut scene = ambient_scene(W, H);
    let m = flat_color(&mut scene, [1.0, 1.0, 1.0]);
    for [x0, y0, x1, y1] in RECTS {
        let p = |x: u32, y: u32| Vec3::new(world_at(x as f64, W, half_x), -world_at(y as f64, H, half_y), 0.0);
        let quad = vec![p(x0, y0), p(x1, y0), p(x1, y1), p(x0, y1)];
        scene.objects.push(Object {
            mesh: mesh(quad, vec![[0, 1, 2], [0, 2, 3]], m),
            model: Mat4::IDENTITY,
            cull_back_faces: false,
        });
    }
    scene
}

fn viridis(v: u32, max: u32) -> [u8; 3] {
    let c: RGBColor = ViridisRGB.get_color_normalized(v as f32, 0.0, max as f32);
    [c.0, c.1, c.2]
}

/// The overdraw view: each pixel the count of rectangles over its centre (one primitive
/// each: the fill rule gives a centre on the shared diagonal to one triangle), through
/// the color map from 0 to the largest count, 3; the legend strip below.
#[test]
fn overdraw_counts_the_rectangles_over_each_pixel_centre() {
    let scene = rects_scene();
    for backend in [Backend::Compute, Backend::Cpu] {
        let frame = render_with(backend, &scene);
        let image = debug_view::overdraw(&frame).unwrap();
        assert_eq!(image.dimensions(), (W, H + LEGEND_HEIGHT));
        for y in 0..H {
            for x in 0..W {
                let inside = |&[x0, y0, x1, y1]: &[u32; 4]| (x0..x1).contains(&x) && (y0..y1).contains(&y);
                let count = RECTS.iter().filter(|r| inside(r)).count() as u32;
                assert_eq!(image.get_pixel(x, y).0, viridis(count, 3), "{backend} ({x}, {y}): {count} rectangles");
            }
        }
    }
}

/// The tiles view: each 16×16 tile the number of triangles whose rectangle of tiles
/// covers it, two per screen rectangle over it.
#[test]
fn tiles_count_the_triangles_binned_to_each_tile() {
    let scene = rects_scene();
    let frame = render_with(Backend::Cpu, &scene);
    let (counts, tiles) =
        tilelight::cpu::tile_counts(&tilelight::cpu::CpuScene::new(&scene), &tilelight::scene::View::of(&scene));
    assert_eq!(tiles, [W / 16, H / 16]);
    let expected = |tx: u32, ty: u32| {
        RECTS
            .iter()
            .filter(|&&[x0, y0, x1, y1]| {
                (x0 / 16..=(x1 - 1) / 16).contains(&tx) && (y0 / 16..=(y1 - 1) / 16).contains(&ty)
            })
            .count() as u32
            * 2
    };
    let max = (0..tiles[1]).flat_map(|ty| (0..tiles[0]).map(move |tx| expected(tx, ty))).max().unwrap();
    assert_eq!(max, 6);
    let image = debug_view::tiles(&frame, &counts, tiles).unwrap();
    for y in 0..H {
        for x in 0..W {
            let want = expected(x / 16, y / 16);
            assert_eq!(counts[(y / 16 * tiles[0] + x / 16) as usize], want, "tile of ({x}, {y})");
            assert_eq!(image.get_pixel(x, y).0, viridis(want, max), "({x}, {y})");
        }
    }
}

/// The triangles view: each pixel the stable color of the triangle the cpu backend sees
/// there (the compute backend's ids are the same), black for the background; the grid's
/// neighbouring triangles get different colors.
#[test]
fn triangles_get_stable_distinct_colors() {
    let scene = pixel_grid_scene(96, 64, true);
    let compute = render_with(Backend::Compute, &scene);
    let cpu = render_with(Backend::Cpu, &scene);
    let image = debug_view::triangles(&compute);
    for (i, px) in image.pixels().enumerate() {
        assert_eq!(px.0, debug_view::triangle_color(cpu.triangle[i]), "pixel {i}");
    }
    let ids: std::collections::BTreeSet<u32> = cpu.triangle.iter().copied().collect();
    let colors: std::collections::BTreeSet<[u8; 3]> = ids.iter().map(|&t| debug_view::triangle_color(t)).collect();
    assert!(colors.len() * 100 >= ids.len() * 99, "{} colors for {} triangles", colors.len(), ids.len());
    assert_eq!(debug_view::triangle_color(tilelight::constants::NO_TRIANGLE), [0; 3]);
}

/// Through the command line: every kind writes a PNG of the view's size (heat maps with
/// their legend), twice the same bytes; a wrong kind, and overdraw on the pipeline
/// backend (which cannot count), are clear errors.
#[test]
fn the_command_line_writes_each_debug_view() {
    let dir = tempfile::tempdir().unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/lecture.toml");
    let file = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_tilelight"))
            .args(["render", scene, "--width", "160", "--height", "120", "--validation", "-o", &file("c.png")])
            .args(extra)
            .output()
            .unwrap()
    };
    let views = [
        "--debug-view",
        "tiles",
        &file("t.png"),
        "--debug-view",
        "overdraw",
        &file("o.png"),
        "--debug-view",
        "triangles",
        &file("i.png"),
    ];
    let out = run(&views);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let first: Vec<Vec<u8>> =
        ["t.png", "o.png", "i.png"].iter().map(|n| std::fs::read(dir.path().join(n)).unwrap()).collect();
    for (name, h) in [("t.png", 120 + LEGEND_HEIGHT), ("o.png", 120 + LEGEND_HEIGHT), ("i.png", 120)] {
        let image = image::open(dir.path().join(name)).unwrap().into_rgb8();
        assert_eq!(image.dimensions(), (160, h), "{name}");
    }
    assert!(run(&views).status.success());
    let again: Vec<Vec<u8>> =
        ["t.png", "o.png", "i.png"].iter().map(|n| std::fs::read(dir.path().join(n)).unwrap()).collect();
    assert_eq!(first, again, "the same bytes on a second run");
    let out = run(&["--debug-view", "tile", &file("x.png")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("allowed kinds: tiles, overdraw, triangles"));
    let out = run(&["--backend", "pipeline", "--debug-view", "overdraw", &file("x.png")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot count"));
}
