//! One small scene per light type: a plane facing the camera, checked pixel by pixel
//! against the lighting spec evaluated in the test (f64), at the exact ray-plane hit point
//! (or ray-sphere, for the sphere). Every test runs on every backend.

mod common;

use common::*;
use glam::DVec3;
use tilelight::Backend;
use tilelight::Frame;

const W: u32 = 64;
const H: u32 = 48;

/// A 4×4 plane at z = 0 facing +Z (the camera), camera at z = 3.
fn plane_scene(material: &str, lights: &str) -> String {
    format!(
        r#"
        [output]
        width = {W}
        height = {H}
        [camera]
        eye = [0.0, 0.0, 3.0]
        target = [0.0, 0.0, 0.0]
        fov_y = 45.0
        [[object]]
        shape = "plane"
        rotate = [90.0, 0.0, 0.0]
        scale = 2.0
        [object.material]
        {material}
        {lights}
        "#
    )
}

fn camera() -> TestCamera {
    TestCamera::new([0.0, 0.0, 3.0], [0.0; 3], [0.0, 1.0, 0.0], 45.0, W, H)
}

/// Checks every interior pixel (those `skip` does not exclude) against the formula.
fn check_plane(out: &Frame, m: TestMaterial, lights: &[TestLight], skip: impl Fn(DVec3) -> bool) -> usize {
    let cam = camera();
    let mut checked = 0;
    for y in 0..H {
        for x in 0..W {
            let p = cam.hit_plane(x, y, DVec3::Z, 0.0).expect("the plane fills the view");
            assert!(out.triangle_at(x, y).is_some(), "pixel ({x}, {y}) missed the plane");
            if skip(p) {
                continue;
            }
            let expected = phong(p, DVec3::Z, cam.eye, m, lights);
            assert_close(out.pixel(x, y), expected, &format!("pixel ({x}, {y}) at {p:?}"));
            checked += 1;
        }
    }
    checked
}

fn grey(v: f64) -> DVec3 {
    DVec3::splat(v)
}

fn ambient_only(backend: Backend) {
    let out = render_toml_with(
        backend,
        &plane_scene(
            "ambient = [0.3, 0.5, 0.7]\ndiffuse = [0.9, 0.9, 0.9]\nspecular = [1.0, 1.0, 1.0]\nshininess = 8.0",
            "[[light]]\ntype = \"ambient\"\nambient = [0.4, 0.6, 0.8]",
        ),
    );
    let m = TestMaterial { ka: DVec3::new(0.3, 0.5, 0.7), kd: grey(0.9), ks: grey(1.0), alpha: 8.0 };
    let lights = [TestLight::Ambient { ia: DVec3::new(0.4, 0.6, 0.8) }];
    check_plane(&out, m, &lights, |_| false);
    // The ambient term alone, written out: (0.12, 0.30, 0.56).
    assert_close(out.pixel(W / 2, H / 2), DVec3::new(0.12, 0.30, 0.56), "centre");
}

fn point_light_falls_off_with_distance_squared(backend: Backend) {
    let out = render_toml_with(backend, &plane_scene(
        "ambient = [0.1, 0.1, 0.1]\ndiffuse = [0.8, 0.6, 0.4]\nspecular = [0.0, 0.0, 0.0]",
        "[[light]]\ntype = \"point\"\nposition = [0.5, 0.25, 1.5]\nambient = [0.5, 0.5, 0.5]\ndiffuse = [2.0, 2.0, 2.0]",
    ));
    let m = TestMaterial { ka: grey(0.1), kd: DVec3::new(0.8, 0.6, 0.4), ks: grey(0.0), alpha: 0.0 };
    let pos = DVec3::new(0.5, 0.25, 1.5);
    let lights = [TestLight::Point { pos, ia: grey(0.5), id: grey(2.0), is: grey(0.0) }];
    assert_eq!(check_plane(&out, m, &lights, |_| false), (W * H) as usize);

    // Directly below the light the hit is at distance 1.5: R = kd · 2 / 2.25 + ka · 0.5 / 2.25.
    let (sx, sy) = camera().project(DVec3::new(0.5, 0.25, 0.0));
    let (x, y) = (sx as u32, sy as u32);
    let p = camera().hit_plane(x, y, DVec3::Z, 0.0).unwrap();
    let d2 = (pos - p).length_squared();
    let cos = (pos - p).normalize().z;
    let by_hand = (m.kd * 2.0 * cos + m.ka * 0.5) / d2;
    assert_close(out.pixel(x, y), by_hand, "below the light");
}

const SPOT_POS: DVec3 = DVec3::new(0.0, 0.0, 2.0);

/// A point and a spot light with a `range`: inside it the model is unchanged, beyond it
/// the light gives nothing, its ambient term included; a ranged light with no pixel in
/// range changes nothing. Pixels within 1 % of a range's boundary are left out (there
/// f32 and f64 may put the cut on different sides).
fn a_light_gives_nothing_beyond_its_range(backend: Backend) {
    let point = DVec3::new(0.3, 0.2, 1.0);
    let spot = DVec3::new(-0.4, -0.3, 1.2);
    let out = render_toml_with(
        backend,
        &plane_scene(
            "ambient = [0.2, 0.2, 0.2]\ndiffuse = [0.7, 0.6, 0.5]\nspecular = [0.0, 0.0, 0.0]",
            "[[light]]\ntype = \"ambient\"\nambient = [0.05, 0.05, 0.05]\n\
             [[light]]\ntype = \"point\"\nposition = [0.3, 0.2, 1.0]\nrange = 1.4\n\
             ambient = [0.5, 0.5, 0.5]\ndiffuse = [1.5, 1.5, 1.5]\n\
             [[light]]\ntype = \"spot\"\nposition = [-0.4, -0.3, 1.2]\ndirection = [0.0, 0.0, -1.0]\n\
             cutoff = 80.0\nrange = 1.6\ndiffuse = [1.2, 1.2, 1.2]\n\
             [[light]]\ntype = \"point\"\nposition = [0.0, 0.0, 50.0]\nrange = 10.0\ndiffuse = [900.0, 0.0, 0.0]",
        ),
    );
    let m = TestMaterial { ka: grey(0.2), kd: DVec3::new(0.7, 0.6, 0.5), ks: grey(0.0), alpha: 0.0 };
    let near = |p: DVec3, at: DVec3, r: f64| ((p - at).length() - r).abs() < 0.01 * r;
    let mut inside = [0, 0];
    let mut outside = [0, 0];
    let cam = camera();
    for y in 0..H {
        for x in 0..W {
            let p = cam.hit_plane(x, y, DVec3::Z, 0.0).unwrap();
            if near(p, point, 1.4) || near(p, spot, 1.6) {
                continue;
            }
            let mut lights = vec![TestLight::Ambient { ia: grey(0.05) }];
            for (k, (at, r)) in [(point, 1.4), (spot, 1.6)].into_iter().enumerate() {
                if (p - at).length() <= r {
                    inside[k] += 1;
                    lights.push(if k == 0 {
                        TestLight::Point { pos: point, ia: grey(0.5), id: grey(1.5), is: grey(0.0) }
                    } else {
                        TestLight::Spot {
                            pos: spot,
                            dir: DVec3::NEG_Z,
                            cutoff_deg: 80.0,
                            e: 0.0,
                            ia: grey(0.0),
                            id: grey(1.2),
                            is: grey(0.0),
                        }
                    });
                } else {
                    outside[k] += 1;
                }
            }
            assert_close(out.pixel(x, y), phong(p, DVec3::Z, cam.eye, m, &lights), &format!("pixel ({x}, {y})"));
        }
    }
    assert!(inside.iter().chain(&outside).all(|&n| n > 100), "both sides of both ranges: {inside:?} {outside:?}");
}

fn spot_scene(backend: Backend, cutoff: f64, exponent: f64) -> (Frame, TestMaterial, [TestLight; 1]) {
    let out = render_toml_with(
        backend,
        &plane_scene(
            "ambient = [0.2, 0.2, 0.2]\ndiffuse = [0.7, 0.8, 0.9]\nspecular = [0.5, 0.5, 0.5]\nshininess = 16.0",
            &format!(
                "[[light]]\ntype = \"spot\"\nposition = [0.0, 0.0, 2.0]\ndirection = [0.0, 0.0, -1.0]\n\
             cutoff = {cutoff:.1}\nexponent = {exponent:.1}\nambient = [1.0, 1.0, 1.0]\n\
             diffuse = [4.0, 4.0, 4.0]\nspecular = [2.0, 2.0, 2.0]"
            ),
        ),
    );
    let m = TestMaterial { ka: grey(0.2), kd: DVec3::new(0.7, 0.8, 0.9), ks: grey(0.5), alpha: 16.0 };
    let light = TestLight::Spot {
        pos: SPOT_POS,
        dir: DVec3::NEG_Z,
        cutoff_deg: cutoff,
        e: exponent,
        ia: grey(1.0),
        id: grey(4.0),
        is: grey(2.0),
    };
    (out, m, [light])
}

fn angle_off_axis(p: DVec3) -> f64 {
    (p - SPOT_POS).normalize().dot(DVec3::NEG_Z).acos().to_degrees()
}

fn spot_is_lit_inside_the_cone_and_black_outside(backend: Backend) {
    let (out, m, lights) = spot_scene(backend, 20.0, 0.0);
    let near_edge = |p: DVec3| (angle_off_axis(p) - 20.0).abs() < 1.0;
    check_plane(&out, m, &lights, near_edge);
    // Inside (centre): lit. Outside (a corner, ~35° off axis): nothing, as there is no other light.
    let centre = out.pixel(W / 2, H / 2);
    assert!(centre[0] > 100, "centre should be lit: {centre:?}");
    assert_eq!(out.pixel(0, 0), [0, 0, 0]);
    assert!(angle_off_axis(camera().hit_plane(0, 0, DVec3::Z, 0.0).unwrap()) > 30.0);
    // The lit disc has the cone's radius: 2 · tan 20° on the plane.
    let lit = (0..W).filter(|&x| out.pixel(x, H / 2)[0] > 0).count() as f64;
    let expected = 2.0 * 2.0 * 20f64.to_radians().tan()
        / (2.0 * 3.0 * 22.5f64.to_radians().tan() * W as f64 / H as f64)
        * W as f64;
    assert!((lit - expected).abs() <= 2.0, "lit span {lit} px, cone predicts {expected:.1} px");
}

fn spot_exponent_shapes_the_profile(backend: Backend) {
    let (out, m, lights) = spot_scene(backend, 60.0, 10.0);
    let checked = check_plane(&out, m, &lights, |p| (angle_off_axis(p) - 60.0).abs() < 1.0);
    assert!(checked > (W * H / 2) as usize);
    // cos^10 falls fast: 25° off axis the rendered pixel keeps well under half the centre's
    // light (cos^10(25°) ≈ 0.37, and the falloff and cosine take more).
    let centre = out.pixel(W / 2, H / 2)[0] as f64;
    let (sx, sy) = camera().project(DVec3::new(2.0 * 25f64.to_radians().tan(), 0.0, 0.0));
    let off = out.pixel(sx as u32, sy as u32)[0] as f64;
    assert!(off < 0.5 * centre && off > 0.0, "profile: {off} at 25° vs {centre} on the axis");
}

fn spot_with_full_cutoff_and_zero_exponent_is_a_point_light(backend: Backend) {
    let (spot, _, _) = spot_scene(backend, 180.0, 0.0);
    let point = render_toml_with(
        backend,
        &plane_scene(
            "ambient = [0.2, 0.2, 0.2]\ndiffuse = [0.7, 0.8, 0.9]\nspecular = [0.5, 0.5, 0.5]\nshininess = 16.0",
            "[[light]]\ntype = \"point\"\nposition = [0.0, 0.0, 2.0]\nambient = [1.0, 1.0, 1.0]\n\
         diffuse = [4.0, 4.0, 4.0]\nspecular = [2.0, 2.0, 2.0]",
        ),
    );
    assert_eq!(spot.rgb, point.rgb);
}

/// The smooth cone (`inner_cutoff`, KHR_lights_punctual): full within 15°, zero past 30°,
/// and between them the point light's every term times
/// ((cos θ − cos 30°) / (cos 15° − cos 30°))², computed here from the definition. Pixels
/// within half a degree of either angle are left out.
fn spot_smooth_cone_falls_off_between_its_angles(backend: Backend) {
    let material = "ambient = [0.2, 0.2, 0.2]\ndiffuse = [0.7, 0.8, 0.9]\nspecular = [0.5, 0.5, 0.5]\nshininess = 16.0";
    let out = render_toml_with(
        backend,
        &plane_scene(
            material,
            "[[light]]\ntype = \"spot\"\nposition = [0.0, 0.0, 2.0]\ndirection = [0.0, 0.0, -1.0]\n\
             cutoff = 30.0\ninner_cutoff = 15.0\nambient = [1.0, 1.0, 1.0]\n\
             diffuse = [4.0, 4.0, 4.0]\nspecular = [2.0, 2.0, 2.0]",
        ),
    );
    let m = TestMaterial { ka: grey(0.2), kd: DVec3::new(0.7, 0.8, 0.9), ks: grey(0.5), alpha: 16.0 };
    let point = [TestLight::Point { pos: SPOT_POS, ia: grey(1.0), id: grey(4.0), is: grey(2.0) }];
    let cam = camera();
    let (mut inside, mut between, mut outside) = (0, 0, 0);
    for y in 0..H {
        for x in 0..W {
            let p = cam.hit_plane(x, y, DVec3::Z, 0.0).unwrap();
            let theta = angle_off_axis(p);
            if (theta - 15.0).abs() < 0.5 || (theta - 30.0).abs() < 0.5 {
                continue;
            }
            let (cos_in, cos_out) = (15f64.to_radians().cos(), 30f64.to_radians().cos());
            let t = ((theta.to_radians().cos() - cos_out) / (cos_in - cos_out)).clamp(0.0, 1.0);
            let expected = if theta > 30.0 { DVec3::ZERO } else { t * t * phong(p, DVec3::Z, cam.eye, m, &point) };
            assert_close(out.pixel(x, y), expected, &format!("pixel ({x}, {y}), {theta:.2}° off the axis"));
            match theta {
                t if t < 15.0 => inside += 1,
                t if t < 30.0 => between += 1,
                _ => outside += 1,
            }
        }
    }
    assert!(inside > 50 && between > 200 && outside > 200, "{inside} inside, {between} between, {outside} outside");
}

fn directional_light(backend: Backend) {
    let out = render_toml_with(
        backend,
        &plane_scene(
            "ambient = [0.1, 0.2, 0.3]\ndiffuse = [0.6, 0.5, 0.4]\nspecular = [0.3, 0.3, 0.3]\nshininess = 4.0",
            "[[light]]\ntype = \"directional\"\ndirection = [1.0, -1.0, -2.0]\nambient = [0.5, 0.5, 0.5]\n\
         diffuse = [0.9, 0.9, 0.9]\nspecular = [0.8, 0.8, 0.8]",
        ),
    );
    let m = TestMaterial { ka: DVec3::new(0.1, 0.2, 0.3), kd: DVec3::new(0.6, 0.5, 0.4), ks: grey(0.3), alpha: 4.0 };
    let lights =
        [TestLight::Directional { dir: DVec3::new(1.0, -1.0, -2.0), ia: grey(0.5), id: grey(0.9), is: grey(0.8) }];
    check_plane(&out, m, &lights, |_| false);
}

fn specular_highlight_sits_at_the_mirror_direction(backend: Backend) {
    // Specular only, sharp. With a directional light, r is the same everywhere and the
    // peak is where v = r: p = eye - t·r on the plane.
    let out = render_toml_with(
        backend,
        &plane_scene(
            "ambient = [0.0, 0.0, 0.0]\ndiffuse = [0.0, 0.0, 0.0]\nspecular = [1.0, 1.0, 1.0]\nshininess = 400.0",
            "[[light]]\ntype = \"directional\"\ndirection = [-0.3, -0.2, -1.0]\nspecular = [1.0, 1.0, 1.0]",
        ),
    );
    let cam = camera();
    let i = -DVec3::new(-0.3, -0.2, -1.0).normalize();
    let r = 2.0 * i.dot(DVec3::Z) * DVec3::Z - i;
    let peak = cam.eye - (cam.eye.z / r.z) * r;
    let (px, py) = cam.project(peak);
    let (mut best, mut bx, mut by) = (0u8, 0, 0);
    for y in 0..H {
        for x in 0..W {
            if out.pixel(x, y)[0] > best {
                (best, bx, by) = (out.pixel(x, y)[0], x, y);
            }
        }
    }
    assert!(best > 200, "highlight too dim: {best}");
    assert!(
        (bx as f64 + 0.5 - px).abs() <= 1.0 && (by as f64 + 0.5 - py).abs() <= 1.0,
        "highlight at ({bx}, {by}), mirror direction predicts ({px:.2}, {py:.2})"
    );
    // Off-peak the formula still holds everywhere.
    let m = TestMaterial { ka: grey(0.0), kd: grey(0.0), ks: grey(1.0), alpha: 400.0 };
    let lights = [TestLight::Directional { dir: -i, ia: grey(0.0), id: grey(0.0), is: grey(1.0) }];
    check_plane(&out, m, &lights, |_| false);
}

fn no_specular_where_the_light_is_behind_the_surface(backend: Backend) {
    // The light comes from behind the plane (i·n < 0). With α = 0 the specular factor
    // would be 1 everywhere; the gate must still keep it out, and diffuse is zero.
    let out = render_toml_with(
        backend,
        &plane_scene(
            "ambient = [0.2, 0.2, 0.2]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [1.0, 1.0, 1.0]\nshininess = 0.0",
            "[[light]]\ntype = \"directional\"\ndirection = [0.3, 0.0, 1.0]\nambient = [0.5, 0.5, 0.5]\n\
         diffuse = [1.0, 1.0, 1.0]\nspecular = [1.0, 1.0, 1.0]",
        ),
    );
    for y in 0..H {
        for x in 0..W {
            assert_close(out.pixel(x, y), grey(0.1), &format!("pixel ({x}, {y}): ambient only"));
        }
    }
}

fn zero_shininess_gives_full_specular_wherever_lit(backend: Backend) {
    let out = render_toml_with(
        backend,
        &plane_scene(
            "ambient = [0.0, 0.0, 0.0]\ndiffuse = [0.2, 0.2, 0.2]\nspecular = [0.5, 0.4, 0.3]\nshininess = 0.0",
            "[[light]]\ntype = \"directional\"\ndirection = [0.5, 0.5, -1.0]\ndiffuse = [1.0, 1.0, 1.0]\n\
         specular = [1.0, 1.0, 1.0]",
        ),
    );
    let i_dot_n = DVec3::new(0.5, 0.5, -1.0).normalize().z.abs();
    let expected = grey(0.2) * i_dot_n + DVec3::new(0.5, 0.4, 0.3);
    for y in 0..H {
        for x in 0..W {
            assert_close(out.pixel(x, y), expected, &format!("pixel ({x}, {y})"));
        }
    }
}

fn several_lights_add_up(backend: Backend) {
    let out = render_toml_with(
        backend,
        &plane_scene(
            "ambient = [0.2, 0.3, 0.4]\ndiffuse = [0.5, 0.4, 0.3]\nspecular = [0.3, 0.3, 0.3]\nshininess = 32.0",
            r#"
        [[light]]
        type = "ambient"
        ambient = [0.1, 0.1, 0.1]
        [[light]]
        type = "point"
        position = [-0.8, 0.5, 1.0]
        diffuse = [0.6, 0.3, 0.3]
        specular = [0.4, 0.4, 0.4]
        [[light]]
        type = "spot"
        position = [0.6, -0.4, 1.5]
        direction = [-0.2, 0.2, -1.0]
        cutoff = 40.0
        exponent = 2.0
        diffuse = [1.5, 1.5, 2.0]
        specular = [1.0, 1.0, 1.0]
        [[light]]
        type = "directional"
        direction = [0.0, 1.0, -1.0]
        ambient = [0.05, 0.05, 0.05]
        diffuse = [0.2, 0.3, 0.2]
        "#,
        ),
    );
    let m = TestMaterial { ka: DVec3::new(0.2, 0.3, 0.4), kd: DVec3::new(0.5, 0.4, 0.3), ks: grey(0.3), alpha: 32.0 };
    let spot_pos = DVec3::new(0.6, -0.4, 1.5);
    let spot_dir = DVec3::new(-0.2, 0.2, -1.0);
    let lights = [
        TestLight::Ambient { ia: grey(0.1) },
        TestLight::Point {
            pos: DVec3::new(-0.8, 0.5, 1.0),
            ia: grey(0.0),
            id: DVec3::new(0.6, 0.3, 0.3),
            is: grey(0.4),
        },
        TestLight::Spot {
            pos: spot_pos,
            dir: spot_dir,
            cutoff_deg: 40.0,
            e: 2.0,
            ia: grey(0.0),
            id: DVec3::new(1.5, 1.5, 2.0),
            is: grey(1.0),
        },
        TestLight::Directional {
            dir: DVec3::new(0.0, 1.0, -1.0),
            ia: grey(0.05),
            id: DVec3::new(0.2, 0.3, 0.2),
            is: grey(0.0),
        },
    ];
    let near_cone_edge =
        |p: DVec3| ((p - spot_pos).normalize().dot(spot_dir.normalize()).acos().to_degrees() - 40.0).abs() < 1.0;
    check_plane(&out, m, &lights, near_cone_edge);
}

fn lit_sphere_matches_ray_sphere_shading(backend: Backend) {
    // Smooth normals on a finely tessellated sphere: the interpolated, renormalized normal
    // is close to the true sphere normal, so the analytic value holds within 1/255 inside
    // the silhouette (away from it, where facets are most visible at grazing angles).
    let (w, h) = (64u32, 64u32);
    let out = render_toml_with(
        backend,
        &format!(
            r#"
        [output]
        width = {w}
        height = {h}
        [camera]
        eye = [0.0, 0.0, 4.0]
        fov_y = 40.0
        [[light]]
        type = "directional"
        direction = [-1.0, -1.0, -1.0]
        diffuse = [0.9, 0.9, 0.9]
        specular = [0.6, 0.6, 0.6]
        [[light]]
        type = "ambient"
        ambient = [0.1, 0.1, 0.1]
        [[object]]
        shape = "sphere"
        segments = 512
        [object.material]
        ambient = [0.5, 0.5, 0.3]
        diffuse = [0.5, 0.5, 0.3]
        specular = [0.8, 0.8, 0.8]
        shininess = 16.0
        "#
        ),
    );
    let cam = TestCamera::new([0.0, 0.0, 4.0], [0.0; 3], [0.0, 1.0, 0.0], 40.0, w, h);
    let m = TestMaterial { ka: DVec3::new(0.5, 0.5, 0.3), kd: DVec3::new(0.5, 0.5, 0.3), ks: grey(0.8), alpha: 16.0 };
    let lights = [
        TestLight::Directional { dir: DVec3::splat(-1.0), ia: grey(0.0), id: grey(0.9), is: grey(0.6) },
        TestLight::Ambient { ia: grey(0.1) },
    ];
    let mut checked = 0;
    for y in 0..h {
        for x in 0..w {
            match cam.hit_sphere(x, y, DVec3::ZERO, 1.0) {
                None => assert!(out.triangle_at(x, y).is_none() || !interior(&out, x, y)),
                Some(p) => {
                    if p.z < 0.4 {
                        continue; // near the silhouette
                    }
                    assert_close(out.pixel(x, y), phong(p, p, cam.eye, m, &lights), &format!("pixel ({x}, {y})"));
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 300, "only {checked} pixels checked");
}

/// `reflection = "blinn-phong"`: the specular term is max(n · h, 0)^α with the halfway
/// vector h of i and v, pixel by pixel on the plane under a point light; and it is not
/// Phong's (the highlight is wider for the same α), so the check tells the two apart.
fn blinn_phong_uses_the_halfway_vector(backend: Backend) {
    let material = "ambient = [0.1, 0.1, 0.1]\ndiffuse = [0.3, 0.2, 0.1]\nspecular = [0.9, 0.9, 0.9]\nshininess = 24.0";
    let light = "[[light]]\ntype = \"point\"\nposition = [0.8, -0.4, 1.2]\ndiffuse = [1.5, 1.5, 1.5]\nspecular = [2.0, 2.0, 2.0]";
    let out = render_toml_with(backend, &format!("reflection = \"blinn-phong\"\n{}", plane_scene(material, light)));
    let m = TestMaterial { ka: grey(0.1), kd: DVec3::new(0.3, 0.2, 0.1), ks: grey(0.9), alpha: 24.0 };
    let pos = DVec3::new(0.8, -0.4, 1.2);
    let lights = [TestLight::Point { pos, ia: grey(0.0), id: grey(1.5), is: grey(2.0) }];
    let cam = camera();
    let mut unlike_phong = 0;
    for y in 0..H {
        for x in 0..W {
            let p = cam.hit_plane(x, y, DVec3::Z, 0.0).unwrap();
            let want = blinn_phong(p, DVec3::Z, cam.eye, m, &lights);
            assert_close(out.pixel(x, y), want, &format!("pixel ({x}, {y})"));
            let phong = quantize(phong(p, DVec3::Z, cam.eye, m, &lights));
            if quantize(want).iter().zip(phong).any(|(&a, b)| a.abs_diff(b) > 3) {
                unlike_phong += 1;
            }
        }
    }
    assert!(unlike_phong > 500, "Blinn–Phong and Phong differ on only {unlike_phong} pixels");
    // Phong stays the default: the same scene without the key is Phong's.
    let default = render_toml_with(backend, &plane_scene(material, light));
    let p = cam.hit_plane(W / 2, H / 2, DVec3::Z, 0.0).unwrap();
    assert_close(default.pixel(W / 2, H / 2), phong(p, DVec3::Z, cam.eye, m, &lights), "default is Phong");
}

on_every_backend!(
    blinn_phong_uses_the_halfway_vector,
    ambient_only,
    a_light_gives_nothing_beyond_its_range,
    point_light_falls_off_with_distance_squared,
    spot_is_lit_inside_the_cone_and_black_outside,
    spot_exponent_shapes_the_profile,
    spot_with_full_cutoff_and_zero_exponent_is_a_point_light,
    spot_smooth_cone_falls_off_between_its_angles,
    directional_light,
    specular_highlight_sits_at_the_mirror_direction,
    no_specular_where_the_light_is_behind_the_surface,
    zero_shininess_gives_full_specular_wherever_lit,
    several_lights_add_up,
    lit_sphere_matches_ray_sphere_shading,
);
