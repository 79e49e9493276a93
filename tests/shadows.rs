//! Shadows (docs/lighting-model.md, "Shadows"): a sphere over a plane casts a shadow whose
//! outline follows from the geometry alone; pixels well inside it get only the ambient
//! terms, pixels well outside the full Phong sum, both computed here from the formulas. A
//! lit convex sphere never shadows itself (no acne), nor does a wall whose smoothed normal
//! turns from its face. Compute (shadow maps) and cpu (rays) are both checked, and on an
//! atrium of boxes (Sponza's shapes) compute against cpu away from the rays' edges.

mod common;

use common::*;
use glam::DVec3;
use tilelight::scene::Scene;
use tilelight::Backend;

const SPHERE_Y: f64 = 1.5;
const RADIUS: f64 = 0.5;
const LIGHT_HEIGHT: f64 = 4.0;

/// A sphere of radius 0.5 at height 1.5 over a 12×12 plane at y = 0, lit by an ambient
/// light and by `light` (a `[[light]]` body, with `shadows = true`).
fn sphere_over_plane(light: &str) -> String {
    let sphere = format!("shape = \"sphere\"\nsegments = 48\ntranslate = [0.0, {SPHERE_Y}, 0.0]\nscale = {RADIUS}");
    over_plane(light, &sphere)
}

/// [`sphere_over_plane`] with another occluder (an `[[object]]` body) in the sphere's place.
fn over_plane(light: &str, occluder: &str) -> String {
    format!(
        r#"
        [output]
        width = 240
        height = 180
        background = [0, 0, 0]
        [camera]
        eye = [0.0, 7.0, 6.0]
        target = [0.0, 0.0, 0.0]
        fov_y = 50.0
        near = 0.5
        far = 50.0
        [[light]]
        type = "ambient"
        ambient = [0.2, 0.2, 0.2]
        [[light]]
        {light}
        ambient = [0.05, 0.05, 0.05]
        shadows = true
        [[object]]
        {occluder}
        [object.material]
        ambient = [0.3, 0.3, 0.3]
        diffuse = [0.6, 0.6, 0.6]
        specular = [0.0, 0.0, 0.0]
        [[object]]
        shape = "plane"
        scale = 6.0
        [object.material]
        ambient = [0.5, 0.4, 0.3]
        diffuse = [0.7, 0.6, 0.5]
        specular = [0.0, 0.0, 0.0]
        "#
    )
}

const PLANE: TestMaterial =
    TestMaterial { ka: DVec3::new(0.5, 0.4, 0.3), kd: DVec3::new(0.7, 0.6, 0.5), ks: DVec3::ZERO, alpha: 0.0 };
const AMBIENT: TestLight = TestLight::Ambient { ia: DVec3::splat(0.2) };

/// Checks every plane pixel against the formula: in shadow (nearer the shadow's centre than
/// 0.8 of its radius) only the ambient terms, lit (beyond 1.2 of it, and within `lit_within`
/// of the centre) the whole sum. `light(reaches)` is the light as the formula sees it.
fn check_shadow(
    backend: Backend,
    scene: &Scene,
    shadow_radius: f64,
    lit_within: f64,
    light: impl Fn(bool) -> TestLight,
) {
    let out = render_with(backend, scene);
    let cam = TestCamera::new([0.0, 7.0, 6.0], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0], 50.0, out.width, out.height);
    let objects = scene.triangle_objects();
    let (mut shadowed, mut lit) = (0, 0);
    for y in 0..out.height {
        for x in 0..out.width {
            let Some(t) = out.triangle_at(x, y) else { continue };
            if objects[t as usize] != 1 {
                continue; // the sphere
            }
            let p = cam.hit_plane(x, y, DVec3::Y, 0.0).expect("the plane is in front of the camera");
            let rho = (p.x * p.x + p.z * p.z).sqrt();
            let reaches = if rho < 0.8 * shadow_radius {
                shadowed += 1;
                false
            } else if rho > 1.2 * shadow_radius && rho < lit_within {
                lit += 1;
                true
            } else {
                continue;
            };
            let expected = phong(p, DVec3::Y, cam.eye, PLANE, &[AMBIENT, light(reaches)]);
            let what = format!("{backend}: plane pixel ({x}, {y}) at {rho:.3} from the shadow's centre");
            assert_close(out.pixel(x, y), expected, &what);
        }
    }
    assert!(shadowed > 100 && lit > 2000, "{backend}: {shadowed} pixels checked in shadow, {lit} lit");
}

/// The light as the formula sees it: its diffuse and specular parts only where it reaches.
fn reaching(id: f64, reaches: bool) -> (DVec3, DVec3, DVec3) {
    let on = if reaches { DVec3::splat(id) } else { DVec3::ZERO };
    (DVec3::splat(0.05), on, on)
}

fn directional_shadow_is_a_disk_under_the_sphere(backend: Backend) {
    let scene =
        parse(&sphere_over_plane("type = \"directional\"\ndirection = [0.0, -1.0, 0.0]\ndiffuse = [0.8, 0.8, 0.8]"));
    // Parallel rays straight down: the shadow is the sphere's own disk.
    check_shadow(backend, &scene, RADIUS, f64::INFINITY, |reaches| {
        let (ia, id, is) = reaching(0.8, reaches);
        TestLight::Directional { dir: DVec3::NEG_Y, ia, id, is }
    });
}

/// The radius of the shadow of the sphere on the plane, from a light `LIGHT_HEIGHT` above
/// the plane on the sphere's vertical axis: the cone tangent to the sphere has half angle
/// asin(r / d), d the distance from the light to the sphere's centre.
fn cone_shadow_radius() -> f64 {
    let d = LIGHT_HEIGHT - SPHERE_Y;
    LIGHT_HEIGHT * (RADIUS / d).asin().tan()
}

fn point_shadow_follows_the_tangent_cone(backend: Backend) {
    let scene = parse(&sphere_over_plane("type = \"point\"\nposition = [0.0, 4.0, 0.0]\ndiffuse = [12.0, 12.0, 12.0]"));
    let pos = DVec3::new(0.0, LIGHT_HEIGHT, 0.0);
    // The plane reaches far to the sides of the light: every face of its cube map is used.
    check_shadow(backend, &scene, cone_shadow_radius(), f64::INFINITY, |reaches| {
        let (ia, id, is) = reaching(12.0, reaches);
        TestLight::Point { pos, ia, id, is }
    });
}

fn spot_shadow_follows_the_tangent_cone(backend: Backend) {
    let scene = parse(&sphere_over_plane(
        "type = \"spot\"\nposition = [0.0, 4.0, 0.0]\ndirection = [0.0, -1.0, 0.0]\ncutoff = 30.0\ndiffuse = [12.0, 12.0, 12.0]",
    ));
    let pos = DVec3::new(0.0, LIGHT_HEIGHT, 0.0);
    // Lit pixels are checked inside the cone only, away from its edge.
    let cone_edge = LIGHT_HEIGHT * 30f64.to_radians().tan();
    check_shadow(backend, &scene, cone_shadow_radius(), 0.9 * cone_edge, |reaches| {
        let (ia, id, is) = reaching(12.0, reaches);
        TestLight::Spot { pos, dir: DVec3::NEG_Y, cutoff_deg: 30.0, e: 0.0, ia, id, is }
    });
}

/// A one-sided occluder: a 1×1 square at height 1.5 facing away from the light, with
/// `cull_back_faces`. The camera would cull it, the light's map must not: it blocks light
/// whichever way it faces. Its shadow is the square; the disk inside it (radius 0.48) is
/// checked as shadowed, and beyond its corners (0.72) lit.
fn a_one_sided_occluder_casts_its_shadow(backend: Backend) {
    let square = "shape = \"plane\"\nscale = 0.5\nrotate = [180.0, 0.0, 0.0]\ntranslate = [0.0, 1.5, 0.0]\ncull_back_faces = true";
    let scene =
        parse(&over_plane("type = \"directional\"\ndirection = [0.0, -1.0, 0.0]\ndiffuse = [0.8, 0.8, 0.8]", square));
    check_shadow(backend, &scene, 0.6, f64::INFINITY, |reaches| {
        let (ia, id, is) = reaching(0.8, reaches);
        TestLight::Directional { dir: DVec3::NEG_Y, ia, id, is }
    });
}

on_backends!(compute: Compute, cpu: Cpu; [
    a_one_sided_occluder_casts_its_shadow,
    directional_shadow_is_a_disk_under_the_sphere,
    point_shadow_follows_the_tangent_cone,
    spot_shadow_follows_the_tangent_cone,
    lit_convex_sphere_shows_no_acne,
    shadows_over_an_empty_scene_show_the_background,
    a_spheres_shadow_survives_on_a_huge_plane_under_a_directional_light,
    a_spheres_shadow_survives_on_a_huge_plane_under_a_distant_point_light,
    a_light_just_under_the_ceiling_lights_the_room,
    a_wall_whose_smoothed_normal_turns_shows_no_acne,
]);

/// A lone sphere lit from `light`: with shadows on it must look as with them off wherever
/// its normal faces the light by more than a facet's width (no acne). Compared with the cpu
/// backend's render without shadows, within 1/255.
fn lit_convex_sphere_shows_no_acne(backend: Backend) {
    let lights = [
        ("directional", "type = \"directional\"\ndirection = [-1.0, -1.0, -0.4]\ndiffuse = [0.9, 0.9, 0.9]\nspecular = [0.5, 0.5, 0.5]", DVec3::new(1.0, 1.0, 0.4)),
        ("grazing directional", "type = \"directional\"\ndirection = [1.0, -0.15, 0.0]\ndiffuse = [0.9, 0.9, 0.9]", DVec3::new(-1.0, 0.15, 0.0)),
        ("point", "type = \"point\"\nposition = [2.5, 2.0, 3.0]\ndiffuse = [14.0, 14.0, 14.0]\nspecular = [8.0, 8.0, 8.0]", DVec3::ZERO),
        ("spot", "type = \"spot\"\nposition = [0.0, 3.0, 3.0]\ndirection = [0.0, -3.0, -3.0]\ncutoff = 40.0\ndiffuse = [14.0, 14.0, 14.0]", DVec3::ZERO),
    ];
    for (name, light, toward) in lights {
        let text = |shadows: bool| {
            format!(
                "[output]\nwidth = 200\nheight = 200\n[camera]\neye = [1.0, 1.5, 5.0]\ntarget = [0.0, 0.0, 0.0]\n\
                 fov_y = 35.0\n[[light]]\ntype = \"ambient\"\nambient = [0.1, 0.1, 0.1]\n[[light]]\n{light}\n\
                 shadows = {shadows}\n[[object]]\nshape = \"sphere\"\nsegments = 64\n[object.material]\n\
                 diffuse = [0.7, 0.5, 0.3]\nspecular = [0.4, 0.4, 0.4]\nshininess = 20.0\n"
            )
        };
        let outputs = tilelight::FrameOutputs { surface: true, ..Default::default() };
        let with = render_outputs(backend, &parse(&text(true)), outputs);
        let without = render_with(Backend::Cpu, &parse(&text(false)));
        let light_position = |n: DVec3| match name {
            "point" => DVec3::new(2.5, 2.0, 3.0) - n,
            "spot" => DVec3::new(0.0, 3.0, 3.0) - n,
            _ => toward,
        };
        let mut checked = 0;
        for y in 0..with.height {
            for x in 0..with.width {
                if with.triangle_at(x, y).is_none() {
                    continue;
                }
                let k = 3 * (y * with.width + x) as usize;
                let n = DVec3::from_array([0, 1, 2].map(|c| with.normals[k + c] as f64));
                // On the unit sphere the point is its normal.
                if n.dot(light_position(n).normalize()) <= 0.15 {
                    continue;
                }
                checked += 1;
                let (got, want) = (with.pixel(x, y), without.pixel(x, y));
                let close = got.iter().zip(want).all(|(&g, w)| (g as i32 - w as i32).abs() <= 1);
                assert!(close, "{backend}, {name}: lit pixel ({x}, {y}) is {got:?} with shadows, {want:?} without");
            }
        }
        assert!(checked > 3000, "{backend}, {name}: only {checked} lit pixels checked");
    }
}

#[test]
fn the_pipeline_backend_refuses_shadows_clearly() {
    let scene = parse(&sphere_over_plane("type = \"directional\"\ndirection = [0.0, -1.0, 0.0]"));
    let mut renderer = validated(Backend::Pipeline);
    let e = renderer.upload(&scene).err().expect("refused").to_string();
    assert!(e.contains("light[1] ") && e.contains("shadows") && e.contains("compute or cpu"), "{e}");
    assert!(renderer.take_messages().is_empty());
}

/// The maps are made at upload: frames of any view create nothing more, and a second view
/// shades with the same maps (its shadowed pixels are again the formula's).
#[test]
fn shadow_maps_are_made_once_per_upload() {
    let scene =
        parse(&sphere_over_plane("type = \"directional\"\ndirection = [0.0, -1.0, 0.0]\ndiffuse = [0.8, 0.8, 0.8]"));
    let mut renderer = validated(Backend::Compute);
    let uploaded = renderer.upload(&scene).unwrap();
    let view = tilelight::scene::View::of(&scene);
    let first = renderer.render(&uploaded, &view).unwrap();
    let after_first = device_counts(&renderer);
    for _ in 0..3 {
        let again = renderer.render(&uploaded, &view).unwrap();
        assert_eq!(again.rgb, first.rgb);
    }
    assert_eq!(device_counts(&renderer), after_first, "a frame created objects or memory");
    // Drawing another scene's maps leaves the frames' targets alone (the maps have targets
    // of their own, kept by the renderer): its first frame creates nothing either.
    let again = renderer.upload(&scene).unwrap();
    let after_upload = device_counts(&renderer);
    let frame = renderer.render(&again, &view).unwrap();
    assert_eq!(frame.rgb, first.rgb);
    assert_eq!(device_counts(&renderer), after_upload, "the frame after an upload reallocated its targets");
    assert!(renderer.take_messages().is_empty());
}

/// Every map of a scene lives in one buffer: more than the device binds is refused at
/// upload, with the bytes and what to change, before anything is rendered.
#[test]
fn shadow_maps_beyond_one_binding_are_refused_clearly() {
    let lights: String = (0..6)
        .map(|i| {
            format!("[[light]]\ntype = \"point\"\nposition = [{i}.0, 4.0, 0.0]\nshadows = true\nshadow_map = 1024\n")
        })
        .collect();
    let scene = parse(&format!("{lights}[[object]]\nshape = \"sphere\"\n"));
    let mut renderer = validated(Backend::Compute);
    let range = renderer.context().unwrap().info().max_storage_buffer_range as u64;
    let bytes = 6 * 6 * 1024 * 1024 * 4u64;
    if bytes <= range {
        return; // a device that binds them all: nothing to refuse
    }
    let e = renderer.upload(&scene).err().expect("refused").to_string();
    assert!(e.contains(&format!("{bytes} bytes (36 maps)")) && e.contains("smaller `shadow_map`"), "{e}");
    assert!(renderer.take_messages().is_empty());
}

/// Lights that cast shadows over a scene with nothing in it: the maps are drawn empty
/// (every texel +∞) and the frame is the background, on both backends.
fn shadows_over_an_empty_scene_show_the_background(backend: Backend) {
    let scene = parse(
        "[output]\nwidth = 32\nheight = 24\nbackground = [0.2, 0.4, 0.6]\n\
         [[light]]\ntype = \"point\"\nposition = [0, 3, 0]\nshadows = true\n\
         [[light]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nshadows = true\n",
    );
    let out = render_with(backend, &scene);
    assert!(out.triangle.iter().all(|&t| t == tilelight::constants::NO_TRIANGLE));
    assert!(out.rgb.chunks(3).all(|p| p == [51, 102, 153]), "{backend}: {:?}", &out.rgb[..3]);
}

/// Shadows against the analytic answer: where nothing lies between a point and the light,
/// the pixel equals the same scene rendered with no shadows (the unshadowed Phong sum), bit
/// for bit; where something does, it is darker. `seen(x, y, object)` says which pixels
/// to check: `Some(true)` lit, `Some(false)` in shadow. Three lights close to or on a
/// surface.
fn unshadowed_where_nothing_occludes(
    backend: Backend,
    scene_text: &str,
    seen: impl Fn(u32, u32, usize) -> Option<bool>,
) {
    let scene = parse(scene_text);
    let mut plain = scene.clone();
    plain.remove_shadows();
    let shadowed = render_with(backend, &scene);
    let unshadowed = render_with(backend, &plain);
    let objects = scene.triangle_objects();
    let (mut lit, mut dark) = (0, 0);
    for y in 0..shadowed.height {
        for x in 0..shadowed.width {
            let Some(t) = shadowed.triangle_at(x, y) else { continue };
            match seen(x, y, objects[t as usize] as usize) {
                Some(true) => {
                    let (a, b) = (shadowed.pixel(x, y), unshadowed.pixel(x, y));
                    assert_eq!(a, b, "{backend}: ({x}, {y}): nothing occludes the light");
                    lit += 1;
                }
                Some(false) => {
                    let (a, b) = (shadowed.pixel(x, y), unshadowed.pixel(x, y));
                    assert!(
                        a.iter().zip(b).all(|(a, b)| *a <= b) && a != b,
                        "{backend}: ({x}, {y}): in the shadow, {a:?} vs {b:?}"
                    );
                    dark += 1;
                }
                None => {}
            }
        }
    }
    assert!(lit > 500, "{backend}: {lit} unoccluded pixels checked ({dark} in shadow)");
}

/// The room of the reliability report: a cube of half-size 5 with a point light 1 mm
/// under its ceiling and a sphere of radius 1 on its floor, seen from inside.
const ROOM: &str = r#"
    [output]
    width = 160
    height = 120
    [camera]
    eye = [0.0, 0.0, 4.5]
    target = [0.0, -4.0, -1.0]
    fov_y = 70.0
    [[light]]
    type = "point"
    position = [0.0, 4.999, 0.0]
    diffuse = [30.0, 30.0, 30.0]
    shadows = true
    [[object]]
    shape = "cube"
    scale = 5.0
    [[object]]
    shape = "sphere"
    segments = 64
    translate = [1.5, -4.0, 0.0]
    "#;

/// Which ROOM pixels are lit: for a pixel of the room's floor or walls (the face its ray
/// leaves the cube through), whether the segment from that point to the light misses the
/// true sphere; `None` within 0.05 of the sphere's shadow outline, and within 0.3 of the
/// room's edges (where the 3 × 3 filter of the compute backend's map reaches across the
/// corner onto the next face, which the light grazes).
fn room_pixel_lit(x: u32, y: u32, object: usize) -> Option<bool> {
    let (light, centre, r) = (DVec3::new(0.0, 4.999, 0.0), DVec3::new(1.5, -4.0, 0.0), 1.0);
    let cam = TestCamera::new([0.0, 0.0, 4.5], [0.0, -4.0, -1.0], [0.0, 1.0, 0.0], 70.0, 160, 120);
    if object != 0 {
        return None;
    }
    let d = cam.ray(x, y);
    // Inside the box, the face the ray leaves through is the nearest one it meets.
    let s = (0..3).map(|k| (5.0f64.copysign(d[k]) - cam.eye[k]) / d[k]).fold(f64::INFINITY, f64::min);
    let p = cam.eye + s * d;
    if (0..3).filter(|&k| p[k].abs() > 4.7).count() > 1 || p.y > 4.9 {
        return None; // near an edge, or the ceiling
    }
    let to = light - p;
    let t = ((centre - p).dot(to) / to.length_squared()).clamp(0.0, 1.0);
    let miss = (p + t * to - centre).length() - r;
    (miss.abs() > 0.05).then_some(miss > 0.0)
}

/// ROOM, on the floor and the walls: lit wherever the segment to the light misses the
/// sphere. On the cpu backend, the rays aim at the light from the offset point. On the
/// compute backend, the walls that run past the light are clipped close to it in the
/// cube map's faces; their map distances come from the texel's ray and the triangle's
/// plane, not from depth interpolated far from the clipped corners, so no false shadow.
fn a_light_just_under_the_ceiling_lights_the_room(backend: Backend) {
    unshadowed_where_nothing_occludes(backend, ROOM, room_pixel_lit);
}

/// The base scene of the reliability report (128×96, a sphere of radius 0.5 at height 0.8
/// over a plane of `scale`, ambient 0.2) with a point light that casts shadows at
/// `position`, of diffuse intensity `diffuse`, seen with `fov_y`.
fn report_scene(position: &str, diffuse: f64, fov_y: f64, scale: f64) -> String {
    format!(
        "[output]\nwidth = 128\nheight = 96\n[camera]\neye = [2.4, 1.9, 4.2]\ntarget = [0.0, 0.5, 0.0]\n\
         fov_y = {fov_y}\n[[light]]\ntype = \"ambient\"\nambient = [0.2, 0.2, 0.2]\n[[light]]\ntype = \"point\"\n\
         position = {position}\ndiffuse = [{diffuse}, {diffuse}, {diffuse}]\nshadows = true\n[[object]]\n\
         shape = \"plane\"\nscale = {scale}\n[[object]]\nshape = \"sphere\"\ntranslate = [0.0, 0.8, 0.0]\n\
         scale = 0.5\n"
    )
}

/// A point light at the bottom pole of a sphere (one of the sphere's vertices) over a
/// plane: nothing lies between the floor and the light, so all of the floor is lit.
#[test]
fn a_light_on_a_spheres_vertex_lights_the_floor_on_the_cpu_backend() {
    let text = report_scene("[0.0, 0.3, 0.0]", 6.0, 45.0, 4.0);
    unshadowed_where_nothing_occludes(Backend::Cpu, &text, |_, _, object| (object == 0).then_some(true));
}

/// A point light at a corner vertex of the plane a sphere floats over: every segment from
/// the sphere to the light runs above the plane, so the sphere is lit as without shadows.
#[test]
fn a_light_on_a_planes_corner_lights_the_sphere_on_the_cpu_backend() {
    let text = report_scene("[4.0, 0.0, 4.0]", 20.0, 30.0, 4.0);
    unshadowed_where_nothing_occludes(Backend::Cpu, &text, |_, _, object| (object == 1).then_some(true));
}

/// The scene of the reliability report with `lights` (`[[light]]` tables with shadows), a
/// ground plane of `scale` and a sphere of radius `radius`: the warnings its upload gives,
/// and those of its own view, on the compute backend.
fn shadow_warnings_with(lights: &str, scale: f64, radius: f64) -> (Vec<String>, Vec<String>) {
    let text = format!(
        "[output]\nwidth = 128\nheight = 96\n[camera]\neye = [2.4, 1.9, 4.2]\ntarget = [0.0, 0.5, 0.0]\n{lights}\n\
         [[object]]\nshape = \"plane\"\nscale = {scale}\n[[object]]\nshape = \"sphere\"\ntranslate = [0.0, 0.8, 0.0]\n\
         scale = {radius}\n"
    );
    let scene = parse(&text);
    let mut renderer = validated(Backend::Compute);
    let uploaded = renderer.upload(&scene).unwrap();
    let view = uploaded.view_warnings(&tilelight::scene::View::of(&scene)).into_iter().map(|w| w.text).collect();
    (uploaded.warnings().to_vec(), view)
}

/// [`shadow_warnings_with`] the report's sphere, of radius 0.5.
fn shadow_warnings(lights: &str, scale: f64) -> (Vec<String>, Vec<String>) {
    shadow_warnings_with(lights, scale, 0.5)
}

/// Shadow maps that cannot resolve an object's shadow say so, naming the light and the
/// object: in a view, where the map a sphere is looked up in has texels of more than a
/// quarter of its size and more than a pixel (a sphere of radius 0.1 under a directional
/// light with maps of 64 texels, over a plane of scale 100); at upload, a light on the sphere (nearer its
/// triangles than its maps' near plane, but not one inside it) and lights the detail budget leaves without detail maps. A plane of
/// scale 100 or a point light 316 units away, which the lights' own maps could not
/// resolve, get detail maps and no warning; so do the examples.
#[test]
fn shadow_maps_too_coarse_or_too_near_are_warned_about() {
    let light = |body: &str| format!("[[light]]\n{body}\nshadows = true\n");
    let directional = "type = \"directional\"\ndirection = [-0.3, -1.0, -0.2]";
    let none = (Vec::<String>::new(), Vec::<String>::new());
    assert_eq!(shadow_warnings(&light(directional), 4.0), none);
    assert_eq!(shadow_warnings(&light(directional), 100.0), none);
    assert_eq!(shadow_warnings(&light("type = \"point\"\nposition = [0.0, 316.0, 0.0]"), 4.0), none);
    let (upload, view) = shadow_warnings_with(&light(&format!("{directional}\nshadow_map = 64")), 100.0, 0.1);
    assert!(upload.is_empty() && view.len() == 1, "{upload:?} {view:?}");
    assert!(
        view[0].starts_with("light[0]: its shadow map's texels are") && view[0].contains("at object[1]"),
        "{view:?}"
    );
    assert!(view[0].contains("raise `shadow_map` (now 64, at most 4096)"), "{view:?}");
    // A light on the sphere's bottom pole (one of its vertices) is nearer it than any near
    // plane; one at its centre is inside its box but half a unit from its triangles, as a
    // lamp in a room is inside the room's box: no warning.
    let (on, _) = shadow_warnings(&light("type = \"point\"\nposition = [0.0, 0.3, 0.0]"), 4.0);
    assert!(
        on.iter().any(|w| w.contains("object[1] comes nearer the light than its shadow maps' near plane")),
        "{on:?}"
    );
    let (inside, _) = shadow_warnings(&light("type = \"point\"\nposition = [0.0, 0.8, 0.0]"), 4.0);
    assert!(inside.is_empty(), "{inside:?}");
    // Five point lights' own maps fill 30 of the 32 maps of 1024² the budget holds: none
    // gets detail maps, and each says so.
    let five: String = (0..5).map(|i| light(&format!("type = \"point\"\nposition = [{i}.0, 4.0, 0.0]"))).collect();
    let (upload, _) = shadow_warnings(&five, 4.0);
    assert_eq!(upload.len(), 5, "{upload:?}");
    assert!(upload[4].starts_with("light[4]: gets no detail shadow maps (the lights before it fill the 128 MiB"));
    // The examples are fine.
    for file in ["lecture.toml", "cornell-box.toml"] {
        let scene =
            tilelight::scene::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples").join(file))
                .unwrap();
        let mut renderer = tilelight::Renderer::new(&tilelight::RendererOptions::default()).unwrap();
        let uploaded = renderer.upload(&scene).unwrap();
        assert!(uploaded.warnings().is_empty(), "{file}");
        assert!(uploaded.view_warnings(&tilelight::scene::View::of(&scene)).is_empty(), "{file}");
    }
}

/// [`sphere_over_a_huge_plane`] under a directional light from above, a little askew.
fn sun_over_a_huge_plane() -> Scene {
    parse(&sphere_over_a_huge_plane(
        "type = \"directional\"\ndirection = [-0.3, -1.0, -0.2]\ndiffuse = [0.8, 0.8, 0.8]",
    ))
}

/// [`sphere_over_a_huge_plane`] under a point light 300 units away.
fn point_over_a_huge_plane() -> Scene {
    parse(&sphere_over_a_huge_plane(
        "type = \"point\"\nposition = [100.0, 282.84, 0.0]\ndiffuse = [72000.0, 72000.0, 72000.0]",
    ))
}

/// A sphere of diameter 1 at height 0.8 over a ground plane of scale 1 000 (2 000 units
/// across), the reliability report's base scene with a bigger plane, lit by `light` (a
/// `[[light]]` body with shadows) and an ambient light.
fn sphere_over_a_huge_plane(light: &str) -> String {
    format!(
        "[output]\nwidth = 128\nheight = 96\n[camera]\neye = [2.4, 1.9, 4.2]\ntarget = [0.0, 0.5, 0.0]\n\
         [[light]]\ntype = \"ambient\"\nambient = [0.2, 0.2, 0.2]\n[[light]]\n{light}\nambient = [0.05, 0.05, 0.05]\n\
         shadows = true\n[[object]]\nshape = \"plane\"\nscale = 1000.0\n[object.material]\n\
         ambient = [0.5, 0.4, 0.3]\ndiffuse = [0.7, 0.6, 0.5]\nspecular = [0.0, 0.0, 0.0]\n[[object]]\n\
         shape = \"sphere\"\nsegments = 48\ntranslate = [0.0, 0.8, 0.0]\nscale = 0.5\n"
    )
}

/// Every plane pixel of `scene` (made by [`sphere_over_a_huge_plane`]) against the formula,
/// where the segment from the plane point toward the light (`toward(p)`: the unit
/// direction and the distance) misses the true sphere by more than 0.06 (lit: the whole
/// sum) or passes through it deeper than that (in shadow: the ambient terms only). The
/// band between is the compute backend's filtered edge: 3 texels of its detail map (about
/// 0.02 units here) and the bias.
/// `light(reaches)` is the light as the formula sees it.
fn check_shadow_on_a_huge_plane(
    backend: Backend,
    scene: &Scene,
    toward: impl Fn(DVec3) -> (DVec3, f64),
    light: impl Fn(bool) -> TestLight,
) {
    let out = render_with(backend, scene);
    let cam = TestCamera::new([2.4, 1.9, 4.2], [0.0, 0.5, 0.0], [0.0, 1.0, 0.0], 45.0, out.width, out.height);
    let (centre, r) = (DVec3::new(0.0, 0.8, 0.0), 0.5);
    let objects = scene.triangle_objects();
    let (mut shadowed, mut lit) = (0, 0);
    for y in 0..out.height {
        for x in 0..out.width {
            let Some(t) = out.triangle_at(x, y) else { continue };
            if objects[t as usize] != 0 {
                continue; // the sphere
            }
            let Some(p) = cam.hit_plane(x, y, DVec3::Y, 0.0) else { continue };
            let (d, length) = toward(p);
            let along = (centre - p).dot(d).clamp(0.0, length);
            let miss = (p + along * d - centre).length() - r;
            let reaches = match miss {
                m if m > 0.06 => true,
                m if m < -0.06 => false,
                _ => continue,
            };
            if reaches {
                lit += 1;
            } else {
                shadowed += 1;
            }
            let expected = phong(p, DVec3::Y, cam.eye, PLANE, &[AMBIENT, light(reaches)]);
            let what = format!("{backend}: plane pixel ({x}, {y}) at {p:.3}, {miss:.3} off the sphere");
            assert_close(out.pixel(x, y), expected, &what);
        }
    }
    assert!(shadowed > 40 && lit > 3000, "{backend}: {shadowed} pixels checked in shadow, {lit} lit");
}

/// The sphere's shadow survives on a plane of scale 1 000 under a directional light: the
/// light's own map spans the whole plane (texels of about 2.7 units, larger than the
/// sphere), so the view's detail map resolves it.
fn a_spheres_shadow_survives_on_a_huge_plane_under_a_directional_light(backend: Backend) {
    let dir = DVec3::new(-0.3, -1.0, -0.2).normalize();
    let scene = sun_over_a_huge_plane();
    check_shadow_on_a_huge_plane(
        backend,
        &scene,
        |_| (-dir, f64::INFINITY),
        |reaches| {
            let (ia, id, is) = reaching(0.8, reaches);
            TestLight::Directional { dir, ia, id, is }
        },
    );
}

/// The same under a point light 300 units away.
fn a_spheres_shadow_survives_on_a_huge_plane_under_a_distant_point_light(backend: Backend) {
    let pos = DVec3::new(100.0, 282.84, 0.0);
    check_shadow_on_a_huge_plane(
        backend,
        &point_over_a_huge_plane(),
        |p| ((pos - p).normalize(), (pos - p).length()),
        |reaches| {
            let (ia, id, is) = reaching(72000.0, reaches);
            TestLight::Point { pos, ia, id, is }
        },
    );
}

/// The shading pass's two variants (`both_shading_variants_make_the_same_frame` in
/// `tests/renderer.rs`) make byte-identical frames where the lookups take detail maps:
/// the sphere's shadow on the plane of scale 1 000 under the sun and under a point light
/// 300 away, whose detail maps the subgroup variant finds through the first map it
/// shuffles round (the slices' depths among it).
#[test]
fn both_shading_variants_make_the_same_shadows_with_detail_maps() {
    for (name, scene) in [("sun", sun_over_a_huge_plane()), ("point", point_over_a_huge_plane())] {
        let (shuffled, _) = render_with_subgroup_shading(&scene, true);
        let (plain, _) = render_with_subgroup_shading(&scene, false);
        assert!(shuffled.rgb == plain.rgb, "{name}: the variants differ");
    }
}

/// A camera moving over the plane of scale 1 000: every view fits its own detail maps, of
/// sizes that change from view to view, yet after the first frame (which makes the frame's
/// targets) no frame creates a Vulkan object or allocates device memory, and each view
/// matches the cpu backend's shadow
/// where the sphere's shadow is deep (the maps were rendered for that view, not left from
/// the one before).
#[test]
fn a_moving_camera_fits_its_detail_maps_without_creating_anything() {
    let scene = sun_over_a_huge_plane();
    let mut renderer = validated(Backend::Compute);
    let uploaded = renderer.upload(&scene).unwrap();
    let mut after_first = None;
    let cpu = tilelight::cpu::CpuScene::new(&scene);
    for k in 0..4 {
        let mut view = tilelight::scene::View::of(&scene);
        view.camera.eye += glam::Vec3::new(0.4 * k as f32, 0.3 * k as f32, -0.2 * k as f32);
        let frame = renderer.render(&uploaded, &view).unwrap();
        let mut reference = tilelight::Frame::default();
        tilelight::cpu::render_view(&cpu, &view, &mut reference);
        let same = frame.rgb.iter().zip(&reference.rgb).filter(|(a, b)| a.abs_diff(**b) <= 1).count();
        assert!(same * 1000 >= frame.rgb.len() * 995, "view {k}: {same} of {} channels agree", frame.rgb.len());
        match after_first {
            None => after_first = Some(device_counts(&renderer)),
            Some(counts) => assert_eq!(device_counts(&renderer), counts, "view {k} created objects or memory"),
        }
    }
    assert!(renderer.take_messages().is_empty());
}

/// OBJ text (no normals, so the loader smooths them over faces sharing a position) of the
/// axis-aligned boxes `boxes`, each `[x0, y0, z0, x1, y1, z1]`, as 12 triangles.
fn boxes_obj(boxes: &[[f64; 6]]) -> String {
    let mut out = String::from("# boxes\n");
    for (k, b) in boxes.iter().enumerate() {
        for i in 0..8 {
            let pick = |bit: usize, lo: f64, hi: f64| if i & bit == 0 { lo } else { hi };
            out += &format!("v {} {} {}\n", pick(1, b[0], b[3]), pick(2, b[1], b[4]), pick(4, b[2], b[5]));
        }
        for q in [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]] {
            let v = |j: usize| 8 * k + q[j] + 1;
            out += &format!("f {} {} {}\nf {} {} {}\n", v(0), v(1), v(2), v(0), v(2), v(3));
        }
    }
    out
}

/// `scene` (TOML naming `mesh = "boxes.obj"`) with the boxes `boxes` written beside it,
/// loaded from a temporary directory.
fn boxes_scene(boxes: &[[f64; 6]], scene: &str) -> Scene {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("boxes.obj"), boxes_obj(boxes)).unwrap();
    std::fs::write(dir.path().join("scene.toml"), scene).unwrap();
    tilelight::scene::load(&dir.path().join("scene.toml")).unwrap()
}

/// A box wall (x from 12 to 12.2) standing on a box floor, in one OBJ without normals: the
/// wall's lower corners share positions with the floor's, so its smoothed normal turns
/// toward the floor's, by 40° halfway up. A sun at 68° to the wall lights it, and nothing
/// occludes it, so with shadows its pixels must be those without, where the wall is more
/// than 0.5 above the floor (nearer, the 3 × 3 filter reaches the floor across the
/// corner): on all but one in a thousand, and those darker by one tap of the nine at most
/// (the tolerance's cap of two texels, where the normal turns most). A tolerance taken
/// from the shading normal's angle, which faces the light more than the wall does, drew a
/// moiré of acne over 1 174 of its pixels.
fn a_wall_whose_smoothed_normal_turns_shows_no_acne(backend: Backend) {
    let boxes = [[-12.0, -0.2, -6.0, 12.0, 0.0, 6.0], [12.0, 0.0, -6.0, 12.2, 9.0, 6.0]];
    let text = |shadows: bool| {
        format!(
            "[output]\nwidth = 256\nheight = 192\n[camera]\neye = [-10.0, 2.0, 0.5]\ntarget = [12.0, 4.0, 0.0]\n\
             fov_y = 60.0\nnear = 0.1\nfar = 100.0\n[[light]]\ntype = \"directional\"\n\
             direction = [0.45, -1.0, 0.5]\ndiffuse = [0.8, 0.8, 0.8]\nshadows = {shadows}\n[[object]]\n\
             mesh = \"boxes.obj\"\n"
        )
    };
    let (with, without) = (
        render_with(backend, &boxes_scene(&boxes, &text(true))),
        render_with(backend, &boxes_scene(&boxes, &text(false))),
    );
    let cam = TestCamera::new([-10.0, 2.0, 0.5], [12.0, 4.0, 0.0], [0.0, 1.0, 0.0], 60.0, 256, 192);
    let (mut checked, mut differ) = (0, Vec::new());
    for y in 0..with.height {
        for x in 0..with.width {
            // The wall's face toward the floor, x = 12, well above the floor.
            let Some(p) = cam.hit_plane(x, y, DVec3::X, 12.0) else { continue };
            if p.y < 0.5 || p.y > 8.8 || p.z.abs() > 5.8 || with.triangle_at(x, y).is_none_or(|t| t < 12) {
                continue;
            }
            checked += 1;
            let (a, b) = (with.pixel(x, y), without.pixel(x, y));
            if a != b {
                // One texel of the nine, at most, and on few pixels.
                let ninth = a.iter().zip(b).all(|(&a, b)| a <= b && 9 * (b - a) as u32 <= b as u32 + 9);
                assert!(ninth, "{backend}: wall pixel ({x}, {y}) at {p} is {a:?} with shadows, {b:?} without");
                differ.push((x, y));
            }
        }
    }
    assert!(checked > 5000, "{backend}: only {checked} wall pixels checked");
    assert!(
        differ.len() * 1000 <= checked,
        "{backend}: {} of {checked} wall pixels darker with shadows: {differ:?}",
        differ.len()
    );
}

/// Renders `scene` on the compute backend (shadow maps) and the cpu backend (rays) and
/// asserts that they differ by more than 32/255 on at most 0.02 % of the pixels away from
/// the rays' edges (no edge of the cpu image within 3 pixels: its 7 × 7 neighbourhood
/// spans at most 32/255 in every channel), and that more than half the pixels are away
/// from edges.
fn assert_maps_match_rays_away_from_edges(name: &str, scene: &Scene) {
    let (gpu, cpu) = (render_with(Backend::Compute, scene), render_with(Backend::Cpu, scene));
    let (w, h) = (cpu.width as i64, cpu.height as i64);
    let mut away = 0;
    let mut wrong = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let flat = (0..3).all(|c| {
                let around = (-3..=3).flat_map(|dy| (-3..=3).map(move |dx| (x + dx, y + dy)));
                let values: Vec<u8> = around
                    .filter(|&(u, v)| u >= 0 && v >= 0 && u < w && v < h)
                    .map(|(u, v)| cpu.pixel(u as u32, v as u32)[c])
                    .collect();
                values.iter().max().unwrap() - values.iter().min().unwrap() <= 32
            });
            if !flat {
                continue;
            }
            away += 1;
            let (a, b) = (gpu.pixel(x as u32, y as u32), cpu.pixel(x as u32, y as u32));
            if a.iter().zip(b).any(|(a, b)| a.abs_diff(b) > 32) {
                wrong.push((x, y, a, b));
            }
        }
    }
    let total = (w * h) as usize;
    assert!(away * 2 > total, "{name}: only {away} of {total} pixels away from edges");
    assert!(
        wrong.len() * 5000 <= total,
        "{name}: {} pixels differ away from edges, {:?}",
        wrong.len(),
        &wrong[..wrong.len().min(8)]
    );
}

/// A point light in the middle of a closed room of boxes, with a small box off each of
/// the six axes that casts its shadow on the wall that axis meets, each off the wall's
/// centre in both of its directions: every face of the light's cube holds a shadow that
/// a face seen mirrored or turned would move. Seen from two opposite corners (three walls
/// each), the compute backend's maps match the cpu backend's rays away from edges, as on
/// the atrium. The shading pass finds a point's place in a cube face from the face's axes
/// rather than its matrix (`cube_face_axes` in `shaders/lighting.glsl`).
#[test]
fn every_face_of_a_point_lights_cube_matches_the_rays() {
    let mut boxes = vec![
        [-4.2, -4.2, -4.2, 4.2, -4.0, 4.2], // floor and ceiling
        [-4.2, 4.0, -4.2, 4.2, 4.2, 4.2],
        [-4.2, -4.0, -4.2, -4.0, 4.0, 4.2], // walls
        [4.0, -4.0, -4.2, 4.2, 4.0, 4.2],
        [-4.0, -4.0, -4.2, 4.0, 4.0, -4.0],
        [-4.0, -4.0, 4.0, 4.0, 4.0, 4.2],
    ];
    let centres = [
        [1.5, 0.5, 0.25],
        [-1.5, 0.25, -0.5],
        [0.5, 1.5, -0.25],
        [-0.25, -1.5, 0.5],
        [0.25, -0.5, 1.5],
        [-0.5, 0.25, -1.5],
    ];
    for c in centres {
        boxes.push([c[0] - 0.2, c[1] - 0.2, c[2] - 0.2, c[0] + 0.2, c[1] + 0.2, c[2] + 0.2]);
    }
    for (name, eye, target) in [("corner +", 3.5, -4.0), ("corner -", -3.5, 4.0)] {
        let text = format!(
            "[output]\nwidth = 320\nheight = 240\n[camera]\neye = [{eye}, {eye}, {eye}]\n\
             target = [{target}, {target}, {target}]\nfov_y = 70.0\nnear = 0.05\nfar = 50.0\n\
             [[light]]\ntype = \"ambient\"\nambient = [0.15, 0.15, 0.15]\n[[light]]\ntype = \"point\"\n\
             position = [0.0, 0.0, 0.0]\ndiffuse = [10.0, 10.0, 10.0]\nshadows = true\n[[object]]\n\
             mesh = \"boxes.obj\"\n[object.material]\nambient = [0.8, 0.8, 0.8]\ndiffuse = [0.8, 0.8, 0.8]\n"
        );
        assert_maps_match_rays_away_from_edges(name, &boxes_scene(&boxes, &text));
    }
}

/// An atrium of boxes, the shapes of Sponza that shadow maps find hard: columns under
/// capitals, a gallery slab and a thin balustrade, ledges and window jambs along the
/// walls, all in one OBJ without normals (so smoothed across every crease, as a real
/// file without `vn` is). Under a point light in the middle, a spot from above and a sun,
/// the compute backend's maps may differ from the cpu backend's rays by more than 32/255
/// on at most 0.02 % of the pixels away from the rays' edges (no edge of the cpu image
/// within 3 pixels: its 7 × 7 neighbourhood spans at most 32/255 in every channel). Before
/// the tolerance followed the face, the sun drew acne on the end wall: 0.025 %.
#[test]
fn an_atrium_of_boxes_matches_the_rays_away_from_edges() {
    let mut boxes = vec![
        [-12.0, -0.2, -6.0, 12.0, 0.0, 6.0], // floor
        [-12.0, 0.0, -6.2, 12.0, 9.0, -6.0], // long walls
        [-12.0, 0.0, 6.0, 12.0, 9.0, 6.2],
        [-12.2, 0.0, -6.0, -12.0, 9.0, 6.0], // end walls
        [12.0, 0.0, -6.0, 12.2, 9.0, 6.0],
    ];
    for s in [-1.0f64, 1.0] {
        let z = 4.0 * s;
        for k in -5..=5 {
            let x = 2.0 * k as f64;
            boxes.push([x - 0.3, 0.0, z - 0.3, x + 0.3, 3.6, z + 0.3]); // column
            boxes.push([x - 0.4, 3.6, z - 0.4, x + 0.4, 3.8, z + 0.4]); // capital
            boxes.push([x - 0.25, 4.3, z - 0.25, x + 0.25, 7.5, z + 0.25]); // upper column
        }
        let (lo, hi) = if s > 0.0 { (z - 0.4, 6.0) } else { (-6.0, z + 0.4) };
        boxes.push([-11.0, 3.8, lo, 11.0, 4.3, hi]); // gallery slab
        let (lo, hi) = if s > 0.0 { (z - 0.45, z - 0.3) } else { (z + 0.3, z + 0.45) };
        boxes.push([-11.0, 4.3, lo, 11.0, 5.2, hi]); // balustrade
        let w = 6.0 * s;
        let (lo, hi) = if s > 0.0 { (w - 0.25, w) } else { (w, w + 0.25) };
        for y in [2.0, 6.2, 8.6] {
            boxes.push([-12.0, y, lo, 12.0, y + 0.2, hi]); // ledges
        }
        let (lo, hi) = if s > 0.0 { (w - 0.12, w) } else { (w, w + 0.12) };
        for k in -5..5 {
            let x = 2.0 * k as f64 + 1.0;
            boxes.push([x - 0.6, 5.0, lo, x - 0.5, 7.0, hi]); // window jambs and lintel
            boxes.push([x + 0.5, 5.0, lo, x + 0.6, 7.0, hi]);
            boxes.push([x - 0.6, 7.0, lo, x + 0.6, 7.1, hi]);
        }
    }
    let lights = [
        ("point", "type = \"point\"\nposition = [1.0, 6.0, 0.3]\ndiffuse = [40.0, 40.0, 40.0]"),
        (
            "spot",
            "type = \"spot\"\nposition = [3.0, 12.0, 1.0]\ndirection = [-0.3, -1.0, -0.2]\ncutoff = 45.0\n\
             diffuse = [120.0, 120.0, 120.0]",
        ),
        ("directional", "type = \"directional\"\ndirection = [0.45, -1.0, 0.5]\ndiffuse = [0.8, 0.8, 0.8]"),
    ];
    for (name, light) in lights {
        let text = format!(
            "[output]\nwidth = 320\nheight = 240\nbackground = [0.1, 0.1, 0.12]\n[camera]\n\
             eye = [-10.0, 2.0, 0.5]\ntarget = [6.0, 5.0, -0.5]\nfov_y = 60.0\nnear = 0.1\nfar = 100.0\n\
             [[light]]\ntype = \"ambient\"\nambient = [0.1, 0.1, 0.1]\n[[light]]\n{light}\nshadows = true\n\
             [[object]]\nmesh = \"boxes.obj\"\n[object.material]\nambient = [0.8, 0.8, 0.8]\n\
             diffuse = [0.8, 0.8, 0.8]\n"
        );
        let scene = boxes_scene(&boxes, &text);
        assert_maps_match_rays_away_from_edges(name, &scene);
    }
}

/// One renderer alternating a view that gives the light detail maps (over the plane of
/// scale 1 000) and one that gives none (up at the sky): each frame's shading is
/// specialized for its view (the detail maps' lookup compiled in or out), both variants
/// are made at upload, and a view's frame is the same before and after the other's.
#[test]
fn views_with_and_without_detail_maps_alternate_on_one_renderer() {
    let scene = sun_over_a_huge_plane();
    let mut renderer = validated(Backend::Compute);
    let uploaded = renderer.upload(&scene).unwrap();
    let near = tilelight::scene::View::of(&scene);
    let mut sky = near;
    sky.camera.target = sky.camera.eye + glam::Vec3::Y;
    sky.camera.up = glam::Vec3::Z;
    // The first frame makes the frame's targets; none after it makes anything.
    renderer.render(&uploaded, &sky).unwrap();
    let counts = device_counts(&renderer);
    let first = renderer.render(&uploaded, &near).unwrap();
    let up = renderer.render(&uploaded, &sky).unwrap();
    let again = renderer.render(&uploaded, &near).unwrap();
    assert_eq!(first.rgb, again.rgb, "the near view changed after the sky's");
    assert!((0..up.height).all(|y| (0..up.width).all(|x| up.triangle_at(x, y).is_none())), "the sky shows a triangle");
    let cpu = render_with(Backend::Cpu, &scene);
    let same = first.rgb.iter().zip(&cpu.rgb).filter(|(a, b)| a.abs_diff(**b) <= 1).count();
    assert!(same * 1000 >= first.rgb.len() * 995, "{same} of {} channels agree with the cpu's", first.rgb.len());
    assert_eq!(device_counts(&renderer), counts, "a frame made a pipeline or memory");
    assert!(renderer.take_messages().is_empty());
}
