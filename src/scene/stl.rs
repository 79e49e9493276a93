//! STL meshes, ASCII and binary.
//!
//! The format is told by the file's size, not by its first word: a binary STL is an
//! 80-byte header, a little-endian facet count N and 50 bytes per facet, 84 + 50·N bytes
//! in all, and many binary files' headers start with `solid` as ASCII ones do. A file
//! whose size fits no count and that starts with `solid` is ASCII. (`stl_io` decides by
//! the first word alone, so it reads such binary files as ASCII, and an ASCII file whose
//! first line is `solid` with no name as binary; it also gives no line with its errors
//! and refuses the non-finite facet normals that some exporters write for degenerate
//! facets. Hence the two small readers here.)
//!
//! Smooth normals (`Options::smooth`) weld the corners by exact position and average the
//! faces around each, area-weighted; flat ones are the file's facet normals where they
//! are finite and not zero, else each triangle's own. Degenerate triangles are kept.
//! Facets are numbered from 0 in messages.

use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;

use super::{input, model::Options, Mesh, Scene, DEFAULT_MATERIAL};
use crate::error::{SceneError, Warning};

/// One facet as the file gives it: its normal and its corners.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Facet {
    normal: Vec3,
    corners: [Vec3; 3],
}

/// Bytes before a binary STL's facets: the header and the facet count.
const BINARY_HEADER: usize = 84;
/// Bytes of one binary facet: normal, three corners, attribute byte count.
const BINARY_FACET: usize = 50;

/// Loads the STL file `path`: one mesh with one default material.
pub fn load(path: &Path, scene: &mut Scene, options: Options) -> Result<Mesh, SceneError> {
    let err = |line: Option<usize>, message: String| SceneError { file: path.to_path_buf(), line, message };
    let bytes = input::read_bytes(path, "mesh", input::MAX_MESH_BYTES)?;
    let (facets, warning) = parse(&bytes).map_err(|(line, message)| err(line, message))?;
    if facets.is_empty() {
        return Err(err(None, "has no facets; a mesh needs at least one triangle".into()));
    }
    scene.sources.push(super::Source { path: path.to_path_buf(), role: "a mesh of the scene".into() });
    if let Some(message) = warning {
        scene.warnings.push(Warning { file: path.to_path_buf(), line: None, message });
    }
    let material = scene.add_material(DEFAULT_MATERIAL);
    let mut mesh = if options.smooth { smooth_mesh(&facets) } else { flat_mesh(&facets) };
    mesh.tri_material = vec![material; mesh.indices.len()];
    Ok(mesh)
}

/// An error's line (ASCII files) and its message.
type Failure = (Option<usize>, String);

/// The facets of a whole STL file, ASCII or binary, and a warning about bytes a binary
/// file has past its facets. Corners must be finite.
fn parse(bytes: &[u8]) -> Result<(Vec<Facet>, Option<String>), Failure> {
    let declared = binary_count(bytes);
    let size = bytes.len() as u64;
    let binary_size = |n: u64| BINARY_HEADER as u64 + BINARY_FACET as u64 * n;
    match declared {
        Some(n) if binary_size(n) == size => Ok((read_binary(bytes)?, None)),
        _ if starts_with_solid(bytes) => match read_ascii(bytes) {
            Ok(facets) => Ok((facets, None)),
            Err((line, message)) => {
                // A binary file whose header starts with `solid` but whose size is wrong.
                let hint = match declared {
                    Some(n) if bytes.contains(&0) => format!(
                        " (if it is a binary STL, its header declares {n} facets, {} bytes, but the file has {size} \
                         bytes)",
                        binary_size(n)
                    ),
                    _ => String::new(),
                };
                Err((line, format!("invalid ASCII STL: {message}{hint}")))
            }
        },
        Some(n) if binary_size(n) < size => {
            let extra = size - binary_size(n);
            let warning = format!("has {extra} bytes after its {n} facets (binary STL); they are ignored");
            Ok((read_binary(bytes)?, Some(warning)))
        }
        Some(n) => Err((
            None,
            format!(
                "binary STL truncated: its header declares {n} facets, {} bytes with the 84-byte header, but the \
                 file has {size} bytes",
                binary_size(n)
            ),
        )),
        None => Err((
            None,
            format!(
                "neither an ASCII STL (which starts with `solid`) nor a binary one (at least 84 bytes); the file has \
                 {size} bytes"
            ),
        )),
    }
}

/// The facet count of a binary STL's header, if the file is long enough to have one.
fn binary_count(bytes: &[u8]) -> Option<u64> {
    let count: [u8; 4] = bytes.get(80..BINARY_HEADER)?.try_into().ok()?;
    Some(u32::from_le_bytes(count).into())
}

/// Whether the first word of the file is `solid` (in any case).
fn starts_with_solid(bytes: &[u8]) -> bool {
    let first = bytes.split(u8::is_ascii_whitespace).find(|w| !w.is_empty());
    first.is_some_and(|w| w.eq_ignore_ascii_case(b"solid"))
}

/// The facets of a binary STL whose size the caller checked.
fn read_binary(bytes: &[u8]) -> Result<Vec<Facet>, Failure> {
    let count = binary_count(bytes).unwrap_or(0) as usize;
    let records = bytes[BINARY_HEADER..].chunks_exact(BINARY_FACET).take(count);
    let mut facets = Vec::with_capacity(count);
    for (i, record) in records.enumerate() {
        let f = |k: usize| {
            let at = 12 * k;
            let float = |o: usize| f32::from_le_bytes([record[o], record[o + 1], record[o + 2], record[o + 3]]);
            Vec3::new(float(at), float(at + 4), float(at + 8))
        };
        let facet = Facet { normal: f(0), corners: [f(1), f(2), f(3)] };
        check_corners(i, &facet).map_err(|message| (None, message))?;
        facets.push(facet);
    }
    Ok(facets)
}

/// An error unless all of facet `i`'s corners are finite.
fn check_corners(i: usize, facet: &Facet) -> Result<(), String> {
    match facet.corners.iter().position(|c| !c.is_finite()) {
        None => Ok(()),
        Some(k) => Err(corner_error(i, k, facet.corners[k])),
    }
}

fn corner_error(facet: usize, corner: usize, p: Vec3) -> String {
    format!("facet {facet}: vertex {corner} {p} is not finite; allowed: finite numbers")
}

/// Where an ASCII reader stands: between solids, or inside a facet waiting for a keyword.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Expect {
    Solid,
    FacetOrEndsolid,
    OuterLoop,
    Vertex(usize),
    Endloop,
    Endfacet,
}

impl Expect {
    fn describe(self) -> &'static str {
        match self {
            Expect::Solid => "`solid`",
            Expect::FacetOrEndsolid => "`facet normal x y z` or `endsolid`",
            Expect::OuterLoop => "`outer loop`",
            Expect::Vertex(_) => "`vertex x y z`",
            Expect::Endloop => "`endloop` (a facet has 3 vertices)",
            Expect::Endfacet => "`endfacet`",
        }
    }
}

/// The facets of an ASCII STL: one or more `solid … endsolid` blocks of
/// `facet normal … outer loop, vertex ×3, endloop endfacet`, one keyword group a line,
/// keywords in any case. The error gives the line and what was expected there.
fn read_ascii(bytes: &[u8]) -> Result<Vec<Facet>, Failure> {
    let mut facets = Vec::new();
    let mut expect = Expect::Solid;
    let mut facet = Facet { normal: Vec3::ZERO, corners: [Vec3::ZERO; 3] };
    let mut last_line = 0;
    for (n, raw) in bytes.split(|&b| b == b'\n').enumerate() {
        let line = n + 1;
        let words: Vec<&[u8]> = raw.split(u8::is_ascii_whitespace).filter(|w| !w.is_empty()).collect();
        let Some(&keyword) = words.first() else {
            continue;
        };
        last_line = line;
        let is = |k: &str| keyword.eq_ignore_ascii_case(k.as_bytes());
        let fail = |message: String| Err((Some(line), message));
        let found = || String::from_utf8_lossy(raw).trim().to_string();
        let three = |from: usize| {
            numbers(&words, from).ok_or_else(|| (Some(line), format!("expected 3 numbers in `{}`", found())))
        };
        expect = match expect {
            Expect::Solid if is("solid") => Expect::FacetOrEndsolid,
            Expect::FacetOrEndsolid if is("endsolid") => Expect::Solid,
            Expect::FacetOrEndsolid
                if is("facet") && words.get(1).is_some_and(|w| w.eq_ignore_ascii_case(b"normal")) =>
            {
                facet.normal = three(2)?;
                Expect::OuterLoop
            }
            Expect::OuterLoop if is("outer") && words.get(1).is_some_and(|w| w.eq_ignore_ascii_case(b"loop")) => {
                Expect::Vertex(0)
            }
            Expect::Vertex(k) if is("vertex") => {
                facet.corners[k] = three(1)?;
                if !facet.corners[k].is_finite() {
                    return fail(corner_error(facets.len(), k, facet.corners[k]));
                }
                if k < 2 {
                    Expect::Vertex(k + 1)
                } else {
                    Expect::Endloop
                }
            }
            Expect::Endloop if is("endloop") => Expect::Endfacet,
            Expect::Endfacet if is("endfacet") => {
                facets.push(facet);
                Expect::FacetOrEndsolid
            }
            other => {
                let at = if other == Expect::Solid { String::new() } else { format!(" in facet {}", facets.len()) };
                return fail(format!("expected {}{at}, found `{}`", other.describe(), found()));
            }
        };
    }
    if expect != Expect::Solid {
        return Err((
            Some(last_line),
            format!("the file ends where {} was expected (the file is truncated?)", expect.describe()),
        ));
    }
    Ok(facets)
}

/// The three numbers of `words` from `from` on, exactly three, as f32 (non-finite ones
/// included: the caller decides).
fn numbers(words: &[&[u8]], from: usize) -> Option<Vec3> {
    let rest = words.get(from..)?;
    if rest.len() != 3 {
        return None;
    }
    let number = |w: &[u8]| std::str::from_utf8(w).ok()?.parse::<f32>().ok();
    Some(Vec3::new(number(rest[0])?, number(rest[1])?, number(rest[2])?))
}

/// Corners welded by exact position (+0 and −0 alike), with smooth area-weighted normals.
fn smooth_mesh(facets: &[Facet]) -> Mesh {
    let mut mesh = Mesh::default();
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    for facet in facets {
        let triangle = facet.corners.map(|p| {
            // Adding 0 turns −0 into +0, so that the two weld.
            let key = (p + Vec3::ZERO).to_array().map(f32::to_bits);
            *index.entry(key).or_insert_with(|| {
                mesh.positions.push(p);
                (mesh.positions.len() - 1) as u32
            })
        });
        mesh.indices.push(triangle);
    }
    mesh.normals = Mesh::area_weighted_normals(&mesh.positions, &mesh.indices);
    mesh
}

/// Three corners of its own for each facet, all with the facet's normal: the file's,
/// normalized, where it is finite and not zero, else `(b − a) × (c − a)` normalized
/// (zero for a degenerate triangle).
fn flat_mesh(facets: &[Facet]) -> Mesh {
    let mut mesh = Mesh::default();
    mesh.reserve_exact(3 * facets.len(), facets.len());
    for facet in facets {
        let [a, b, c] = facet.corners;
        let normal = match facet.normal.normalize_or_zero() {
            n if n != Vec3::ZERO => n,
            _ => (b - a).cross(c - a).normalize_or_zero(),
        };
        mesh.push_flat_triangle(facet.corners, normal, 0);
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMOOTH: Options = Options { smooth: true };
    const FLAT: Options = Options { smooth: false };

    /// Two triangles folded along the edge A–B: A B C in the XY plane (normal +Z, twice
    /// its area 4), A D B facing −Y (twice its area 2).
    const A: Vec3 = Vec3::ZERO;
    const B: Vec3 = Vec3::new(2.0, 0.0, 0.0);
    const C: Vec3 = Vec3::new(0.0, 2.0, 0.0);
    const D: Vec3 = Vec3::new(0.0, 0.0, -1.0);

    fn roof() -> Vec<Facet> {
        vec![Facet { normal: Vec3::Z, corners: [A, B, C] }, Facet { normal: Vec3::NEG_Y, corners: [A, D, B] }]
    }

    /// A binary STL of `facets` with `header` at the start of its 80 header bytes, written
    /// by `stl_io`.
    fn binary(facets: &[Facet], header: &[u8]) -> Vec<u8> {
        let v = |p: Vec3| stl_io::Vector::new(p.to_array());
        let triangles: Vec<stl_io::Triangle> =
            facets.iter().map(|f| stl_io::Triangle { normal: v(f.normal), vertices: f.corners.map(v) }).collect();
        let mut bytes = Vec::new();
        stl_io::write_stl(&mut bytes, triangles.iter()).unwrap();
        bytes[..header.len()].copy_from_slice(header);
        bytes
    }

    /// An ASCII STL of `facets`, written here.
    fn ascii(facets: &[Facet]) -> String {
        let mut text = String::from("solid roof\n");
        for f in facets {
            let [x, y, z] = f.normal.to_array();
            text += &format!("  facet normal {x:e} {y:e} {z:e}\n    outer loop\n");
            for p in f.corners {
                text += &format!("      vertex {} {} {}\n", p.x, p.y, p.z);
            }
            text += "    endloop\n  endfacet\n";
        }
        text + "endsolid roof\n"
    }

    fn load_bytes(bytes: &[u8], options: Options) -> (Result<Mesh, SceneError>, Scene) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.stl");
        std::fs::write(&path, bytes).unwrap();
        let mut scene = Scene::default();
        let mesh = load(&path, &mut scene, options);
        (mesh, scene)
    }

    fn load_ok(bytes: &[u8], options: Options) -> Mesh {
        let (mesh, scene) = load_bytes(bytes, options);
        let mesh = mesh.unwrap_or_else(|e| panic!("{e}"));
        mesh.check().unwrap();
        assert_eq!(scene.materials, vec![DEFAULT_MATERIAL]);
        assert_eq!(scene.sources.len(), 1);
        assert!(mesh.tri_material.iter().all(|&m| m == 0));
        mesh
    }

    /// The error of loading `bytes`, checked to name the file.
    fn load_err(bytes: &[u8]) -> SceneError {
        let (mesh, _) = load_bytes(bytes, SMOOTH);
        let e = mesh.expect_err("the file should not load");
        assert!(e.to_string().contains("m.stl"), "{e}");
        e
    }

    fn near(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-6
    }

    #[test]
    fn binary_and_ascii_give_the_same_mesh() {
        for options in [SMOOTH, FLAT] {
            let from_binary = load_ok(&binary(&roof(), b""), options);
            let from_ascii = load_ok(ascii(&roof()).as_bytes(), options);
            assert_eq!(from_binary, from_ascii);
        }
    }

    #[test]
    fn smooth_normals_weld_corners_and_weigh_faces_by_area() {
        let mesh = load_ok(&binary(&roof(), b""), SMOOTH);
        assert_eq!(mesh.positions, [A, B, C, D]);
        assert_eq!(mesh.indices, [[0, 1, 2], [0, 3, 1]]);
        // A and B: 4·(+Z) + 2·(−Y), normalized; C and D: their one face's normal.
        let shared = Vec3::new(0.0, -2.0, 4.0).normalize();
        assert!(near(mesh.normals[0], shared) && near(mesh.normals[1], shared), "{:?}", mesh.normals);
        assert!(near(mesh.normals[2], Vec3::Z) && near(mesh.normals[3], Vec3::NEG_Y));
    }

    #[test]
    fn smooth_welding_is_by_exact_position_with_signed_zeros_alike() {
        let nudged = Vec3::new(2.0 + 2.0 * f32::EPSILON, 0.0, 0.0);
        let facets = [
            Facet { normal: Vec3::Z, corners: [A, B, C] },
            Facet { normal: Vec3::NEG_Y, corners: [Vec3::new(-0.0, 0.0, -0.0), D, nudged] },
        ];
        let mesh = load_ok(&binary(&facets, b""), SMOOTH);
        // −0 welds with A; the nudged copy of B stays apart.
        assert_eq!(mesh.positions.len(), 5);
        assert_eq!(mesh.indices, [[0, 1, 2], [0, 3, 4]]);
    }

    #[test]
    fn flat_normals_are_the_files_where_usable_else_the_triangles() {
        let facets = [
            // Not unit: normalized.
            Facet { normal: Vec3::new(0.0, 0.0, 5.0), corners: [A, B, C] },
            // Zero: the triangle's own, (D − A) × (B − A) = (0, −2, 0).
            Facet { normal: Vec3::ZERO, corners: [A, D, B] },
            // Not finite: the triangle's own.
            Facet { normal: Vec3::new(f32::NAN, 0.0, 1.0), corners: [A, D, B] },
            // Against the winding: the file's, as it is.
            Facet { normal: Vec3::X, corners: [A, B, C] },
            // Degenerate, without a normal: kept, with a zero normal.
            Facet { normal: Vec3::ZERO, corners: [A, B, B] },
        ];
        let mesh = load_ok(&binary(&facets, b""), FLAT);
        assert_eq!((mesh.positions.len(), mesh.indices.len()), (15, 5));
        let expected = [Vec3::Z, Vec3::NEG_Y, Vec3::NEG_Y, Vec3::X, Vec3::ZERO];
        for (t, n) in expected.iter().enumerate() {
            assert_eq!(mesh.indices[t], [3 * t as u32, 3 * t as u32 + 1, 3 * t as u32 + 2]);
            for k in 0..3 {
                assert!(near(mesh.normals[3 * t + k], *n), "facet {t}: {}", mesh.normals[3 * t + k]);
            }
        }
        assert_eq!(&mesh.positions[12..], [A, B, B]);
        // Smooth shading keeps the degenerate triangle too.
        assert_eq!(load_ok(&binary(&facets, b""), SMOOTH).indices.len(), 5);
    }

    #[test]
    fn a_binary_file_whose_header_starts_with_solid_is_read_as_binary() {
        let bytes = binary(&roof(), b"solid roof, exported by a CAD program");
        let mesh = load_ok(&bytes, SMOOTH);
        assert_eq!(mesh.positions, [A, B, C, D]);
        // Cut short, it is neither: the message says what a binary file would need.
        let e = load_err(&bytes[..bytes.len() - 1]);
        assert!(e.message.contains("declares 2 facets") && e.message.contains("184 bytes"), "{e}");
    }

    #[test]
    fn ascii_keywords_in_any_case_with_crlf_and_an_unnamed_solid() {
        let text = ascii(&roof())
            .replace("solid roof", "solid")
            .replace('\n', "\r\n")
            .replace("facet normal", "FACET NORMAL")
            .replace("vertex", "Vertex");
        assert!(text.starts_with("solid\r\n"));
        let mesh = load_ok(text.as_bytes(), SMOOTH);
        assert_eq!(mesh.positions, [A, B, C, D]);
        // Two solids in one file.
        let twice = ascii(&roof()) + &ascii(&roof()[..1]);
        assert_eq!(load_ok(twice.as_bytes(), FLAT).indices.len(), 3);
    }

    #[test]
    fn bytes_after_the_binary_facets_are_a_warning() {
        let mut bytes = binary(&roof(), b"");
        bytes.extend([0; 7]);
        let (mesh, scene) = load_bytes(&bytes, SMOOTH);
        assert_eq!(mesh.unwrap().indices.len(), 2);
        assert!(scene.warnings[0].message.contains("7 bytes after its 2 facets"), "{:?}", scene.warnings);
    }

    #[test]
    fn no_facets_is_an_error() {
        for bytes in [binary(&[], b""), b"solid empty\nendsolid empty\n".to_vec()] {
            let e = load_err(&bytes);
            assert!(e.message.contains("has no facets; a mesh needs at least one triangle"), "{e}");
        }
    }

    #[test]
    fn every_truncation_of_a_binary_file_is_an_error() {
        let bytes = binary(&roof(), b"");
        for len in 0..bytes.len() {
            let e = load_err(&bytes[..len]);
            let expected = if len < BINARY_HEADER { "neither" } else { "truncated" };
            assert!(e.message.contains(expected), "{len}: {e}");
        }
        let e = load_err(&bytes[..150]);
        assert!(e.message.contains("declares 2 facets, 184 bytes") && e.message.contains("150 bytes"), "{e}");
    }

    #[test]
    fn non_finite_corners_name_the_facet() {
        let mut facets = roof();
        facets.push(Facet { normal: Vec3::Z, corners: [A, Vec3::new(1.0, f32::INFINITY, 0.0), C] });
        let e = load_err(&binary(&facets, b""));
        assert!(e.message.contains("facet 2: vertex 1") && e.message.contains("not finite"), "{e}");
        let e = load_err(ascii(&facets).replace("inf", "NaN").as_bytes());
        assert!(e.message.contains("facet 2: vertex 1"), "{e}");
        // The vertex's own line: after `solid`, two facets of 7 lines, `facet`, `outer
        // loop` and vertex 0.
        assert_eq!(e.line, Some(1 + 14 + 3 + 1));
    }

    #[test]
    fn malformed_ascii_names_the_line_and_what_was_expected() {
        let good = ascii(&roof());
        let cases = [
            (good.replacen("vertex 2 0 0", "vertex 2 0", 1), 5, "expected 3 numbers in `vertex 2 0`"),
            (good.replacen("vertex 2 0 0", "vertex 2 zero 0", 1), 5, "expected 3 numbers"),
            (good.replacen("    outer loop\n", "", 1), 3, "expected `outer loop` in facet 0, found `vertex 0 0 0`"),
            (good.replacen("    endloop\n", "      vertex 1 1 1\n    endloop\n", 1), 7, "expected `endloop`"),
            (good.replacen("endsolid roof\n", "", 1), 15, "the file ends where `facet normal x y z` or `endsolid`"),
            (good.replacen("  endfacet\n", "", 1), 8, "expected `endfacet` in facet 0, found `facet normal"),
            ("solid x\nfacet\n".to_string(), 2, "expected `facet normal x y z` or `endsolid`"),
        ];
        for (text, line, message) in cases {
            let e = load_err(text.as_bytes());
            assert!(e.message.contains(message), "{e}");
            assert_eq!(e.line, Some(line), "{e}");
        }
    }

    use crate::scene::test_bytes::noise;

    #[test]
    fn damaged_files_never_panic() {
        for bytes in [binary(&roof(), b""), binary(&roof(), b"solid x"), ascii(&roof()).into_bytes()] {
            for i in 0..bytes.len() {
                for v in [0x00, 0x0a, 0x20, 0x31, 0x7f, 0xff] {
                    let mut damaged = bytes.clone();
                    damaged[i] = v;
                    let _ = parse(&damaged);
                }
            }
        }
        for seed in 0..200 {
            assert!(parse(&noise(seed, 50)).is_err());
            let mut text = b"solid ".to_vec();
            text.extend(noise(seed, 200));
            let _ = parse(&text);
        }
    }

    fn fixture(name: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/models").join(name)
    }

    #[test]
    fn trimesh_binary_icosphere() {
        let path = fixture("icosphere.stl");
        let mut scene = Scene::default();
        let smooth = load(&path, &mut scene, SMOOTH).unwrap();
        // Subdivision 1 of the icosahedron: 42 vertices, 80 triangles, radius 1.
        assert_eq!((smooth.positions.len(), smooth.indices.len()), (42, 80));
        assert!(smooth.positions.iter().all(|p| (p.length() - 1.0).abs() < 1e-5));
        assert!(smooth.normals.iter().zip(&smooth.positions).all(|(n, p)| n.dot(*p) > 0.95));
        let flat = load(&path, &mut scene, FLAT).unwrap();
        assert_eq!((flat.positions.len(), flat.indices.len()), (240, 80));
        for t in &flat.indices {
            let [a, b, c] = t.map(|i| flat.positions[i as usize]);
            let n = flat.normals[t[0] as usize];
            // Outward, and as the winding says.
            assert!(n.dot((a + b + c) / 3.0) > 0.9, "{t:?}");
            assert!(near(n, (b - a).cross(c - a).normalize()), "{t:?}");
        }
    }

    #[test]
    fn trimesh_ascii_box() {
        let path = fixture("box_ascii.stl");
        let mut scene = Scene::default();
        let smooth = load(&path, &mut scene, SMOOTH).unwrap();
        assert_eq!((smooth.positions.len(), smooth.indices.len()), (8, 12));
        let (min, max) = smooth.positions.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        assert_eq!((min, max), (Vec3::new(-1.0, -0.5, -0.25), Vec3::new(1.0, 0.5, 0.25)));
        assert!(smooth.normals.iter().zip(&smooth.positions).all(|(n, p)| n.dot(*p) > 0.0));
        // Flat: every facet normal is one of the six axis directions, pointing outward.
        let flat = load(&path, &mut scene, FLAT).unwrap();
        for (n, p) in flat.normals.iter().zip(&flat.positions) {
            assert!((n.abs().max_element() - 1.0).abs() < 1e-6 && n.dot(*p) > 0.0, "{n} at {p}");
        }
    }
}
