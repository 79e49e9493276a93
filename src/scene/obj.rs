//! OBJ/MTL meshes through `tobj`.
//!
//! Polygons are triangulated (as fans), `usemtl` assigns MTL materials per face, and MTL
//! `Ka/Kd/Ks/Ns` become `k_a/k_d/k_s/α`; a missing value takes the default material's.
//! Without `vn`, normals are smooth and area-weighted, averaged over faces that share a
//! position (texture seams do not split them).

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;

use glam::{Vec2, Vec3, Vec4};

use super::{input, Material, Mesh, Scene, DEFAULT_MATERIAL};
use crate::error::{SceneError, Warning};

pub fn load(path: &Path, scene: &mut Scene) -> Result<Mesh, SceneError> {
    let err = |line: Option<usize>, message: String| SceneError { file: path.to_path_buf(), line, message };
    let text = input::read_text(path, "mesh", input::MAX_MESH_BYTES)?;
    // tobj's errors carry no position, so check the lines it would choke on first.
    check_lines(&text).map_err(|(line, message)| err(Some(line), message))?;

    // Material libraries are read here, not by tobj: a missing one is a warning (its
    // materials fall back to the default), a malformed one an error with its line.
    let dir = path.parent().unwrap_or(Path::new(""));
    let mtl_error: RefCell<Option<SceneError>> = RefCell::new(None);
    let warnings: RefCell<Vec<Warning>> = RefCell::new(Vec::new());
    let libraries: RefCell<Vec<super::mtl_maps::Library>> = RefCell::new(Vec::new());
    let load_mtl = |name: &Path| -> tobj::MTLLoadResult {
        let full = dir.join(name);
        let line = keyword_lines(&text, "mtllib").find(|(_, rest)| Path::new(rest) == name).map(|(n, _)| n);
        if !full.exists() {
            warnings.borrow_mut().push(Warning {
                file: path.to_path_buf(),
                line,
                message: format!(
                    "mtllib `{}`: no such file (tried `{}`); the faces using its materials take the default material",
                    name.display(),
                    full.display()
                ),
            });
            return Ok(Default::default());
        }
        let parsed = input::read_text(&full, "material library", input::MAX_TEXT_BYTES).and_then(|mtl| {
            check_mtl_lines(&mtl).map_err(|(line, message)| SceneError {
                file: full.clone(),
                line: Some(line),
                message,
            })?;
            let parsed = tobj::load_mtl_buf(&mut mtl.as_bytes()).map_err(|e| SceneError {
                file: full.clone(),
                line: None,
                message: format!("invalid material library: {e}"),
            })?;
            libraries.borrow_mut().push(super::mtl_maps::Library { path: full.clone(), text: mtl });
            Ok(parsed)
        });
        parsed.map_err(|e| {
            mtl_error.borrow_mut().get_or_insert(e);
            tobj::LoadError::GenericFailure
        })
    };
    let options = tobj::LoadOptions { triangulate: true, single_index: false, ignore_lines: true, ignore_points: true };
    let (models, materials) = tobj::load_obj_buf(&mut text.as_bytes(), &options, load_mtl)
        .map_err(|e| err(None, format!("invalid OBJ: {e}")))?;
    if let Some(e) = mtl_error.into_inner() {
        return Err(e);
    }
    scene.warnings.extend(warnings.into_inner());
    scene.sources.push(super::Source { path: path.to_path_buf(), role: "a mesh of the scene".into() });
    let of = path.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let libraries = libraries.into_inner();
    for library in &libraries {
        scene.sources.push(super::Source { path: library.path.clone(), role: format!("a material library of `{of}`") });
    }
    let materials = materials.map_err(|e| err(None, format!("cannot load its material libraries: {e}")))?;

    // `usemtl` naming no material of the libraries: those faces take the default material.
    // Sets, so that a file of many materials and switches stays linear.
    let defined: std::collections::HashSet<&str> = materials.iter().map(|m| m.name.as_str()).collect();
    let mut reported: std::collections::HashSet<&str> = std::collections::HashSet::new();
    let mut undefined: Vec<(&str, usize)> = Vec::new();
    for (line, name) in keyword_lines(&text, "usemtl") {
        if !defined.contains(name) && reported.insert(name) {
            undefined.push((name, line));
        }
    }
    if let Some(&(_, first)) = undefined.first() {
        // The first few by name, then how many more: the warning stays one readable line.
        const LISTED: usize = 10;
        let mut names: Vec<String> = undefined.iter().take(LISTED).map(|(n, l)| format!("`{n}` (line {l})")).collect();
        if undefined.len() > LISTED {
            names.push(format!("and {} more", undefined.len() - LISTED));
        }
        let libraries = if keyword_lines(&text, "mtllib").next().is_none() { " (it names no mtllib)" } else { "" };
        scene.warnings.push(Warning {
            file: path.to_path_buf(),
            line: Some(first),
            message: format!(
                "usemtl names materials that no material library defines{libraries}: {}; their faces take the \
                 default material",
                names.join(", ")
            ),
        });
    }
    let mut converted = Vec::with_capacity(materials.len());
    for m in &materials {
        converted.push(convert_material(m).map_err(|message| SceneError {
            file: dir.join(mtl_file_name(&text).unwrap_or_default()),
            line: None,
            message: format!("material `{}`: {message}", m.name),
        })?);
    }
    super::mtl_maps::apply(&materials, &mut converted, &libraries, scene, &of)?;
    let material_ids: Vec<u32> = converted.into_iter().map(|m| scene.add_material(m)).collect();
    let mut default_id = None;

    // tobj starts a new model at every `o`, `g` and `usemtl` and renumbers positions per
    // model, so smooth normals are accumulated across models, keyed by position.
    let key = |p: Vec3| p.to_array().map(f32::to_bits);
    let mut smooth_normals: HashMap<[u32; 3], Vec3> = HashMap::new();
    for model in models.iter().filter(|m| m.mesh.normal_indices.is_empty()) {
        let m = &model.mesh;
        let p = |i: u32| Vec3::from_slice(&m.positions[3 * i as usize..3 * i as usize + 3]);
        for t in m.indices.chunks_exact(3) {
            let [a, b, c] = [p(t[0]), p(t[1]), p(t[2])];
            let weighted = (b - a).cross(c - a); // twice the area times the unit normal
            for v in [a, b, c] {
                *smooth_normals.entry(key(v)).or_insert(Vec3::ZERO) += weighted;
            }
        }
    }

    let mut mesh = Mesh::default();
    // Texture coordinates and colours for every vertex, where some model has them.
    let any_uvs = models.iter().any(|m| !m.mesh.texcoord_indices.is_empty());
    let any_colors = models.iter().any(|m| !m.mesh.vertex_color.is_empty());
    for model in &models {
        let m = &model.mesh;
        let material = match m.material_id.and_then(|i| material_ids.get(i)) {
            Some(&id) => id,
            None => *default_id.get_or_insert_with(|| scene.add_material(DEFAULT_MATERIAL)),
        };
        let positions: Vec<Vec3> = m.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect();
        let has_normals = !m.normal_indices.is_empty();
        let file_normals: Vec<Vec3> = m.normals.chunks_exact(3).map(|n| Vec3::new(n[0], n[1], n[2])).collect();
        let smooth: Vec<Vec3> = if has_normals {
            Vec::new()
        } else {
            positions.iter().map(|p| smooth_normals.get(&key(*p)).copied().unwrap_or(Vec3::ZERO)).collect()
        };

        let texcoords: Vec<Vec2> = m.texcoords.chunks_exact(2).map(|t| Vec2::new(t[0], 1.0 - t[1])).collect();
        let has_uvs = !m.texcoord_indices.is_empty();
        let colors: Vec<Vec4> = m.vertex_color.chunks_exact(3).map(|c| vertex_color([c[0], c[1], c[2]])).collect();

        // One mesh vertex per distinct (position, normal, texture coordinate) of this model.
        let mut remap: HashMap<(u32, u32, u32), u32> = HashMap::new();
        let mut corners = Vec::with_capacity(m.indices.len());
        for (k, &pi) in m.indices.iter().enumerate() {
            let ni = if has_normals { m.normal_indices[k] } else { pi };
            let ti = if has_uvs { m.texcoord_indices[k] } else { 0 };
            let id = *remap.entry((pi, ni, ti)).or_insert_with(|| {
                let normal = if has_normals { file_normals[ni as usize] } else { smooth[pi as usize] };
                mesh.positions.push(positions[pi as usize]);
                mesh.normals.push(normal.normalize_or_zero());
                if any_uvs {
                    mesh.uvs.push(if has_uvs { texcoords[ti as usize] } else { Vec2::ZERO });
                }
                if any_colors {
                    mesh.colors.push(colors.get(pi as usize).copied().unwrap_or(Vec4::ONE));
                }
                (mesh.positions.len() - 1) as u32
            });
            corners.push(id);
        }
        for t in corners.chunks_exact(3) {
            mesh.indices.push([t[0], t[1], t[2]]);
            mesh.tri_material.push(material);
        }
    }
    if mesh.indices.is_empty() {
        return Err(err(None, "has no faces (`f` lines); a mesh needs at least one triangle".into()));
    }
    Ok(mesh)
}

/// An OBJ vertex colour (`v x y z r g b`), sRGB-encoded as PLY's are, in linear RGBA.
fn vertex_color(c: [f32; 3]) -> Vec4 {
    let [r, g, b] = c.map(|v| super::texture::srgb_to_linear(v.clamp(0.0, 1.0)));
    Vec4::new(r, g, b, 1.0)
}

/// The lines (1-based) that start with `keyword`, and the rest of each, trimmed.
fn keyword_lines<'a>(text: &'a str, keyword: &'a str) -> impl Iterator<Item = (usize, &'a str)> + 'a {
    text.lines().enumerate().filter_map(move |(n, l)| {
        let rest = l.trim_start().strip_prefix(keyword)?;
        (rest.is_empty() || rest.starts_with(char::is_whitespace)).then(|| (n + 1, rest.trim()))
    })
}

/// Checks the numbers of an MTL file's `Ka Kd Ks Ke Tf Ns Ni d Tr illum` lines. Returns the
/// first bad line (1-based) and what is wrong with it.
fn check_mtl_lines(text: &str) -> Result<(), (usize, String)> {
    for (n, raw) in text.lines().enumerate() {
        let content = raw.split('#').next().unwrap_or("");
        let mut words = content.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        let args: Vec<&str> = words.collect();
        let (want, what) = match keyword {
            "Ka" | "Kd" | "Ks" | "Ke" | "Tf" => (3, "3 finite numbers (r g b)"),
            "Ns" | "Ni" | "d" | "Tr" => (1, "a finite number"),
            "illum" => (1, "an illumination model (an integer from 0 to 255)"),
            _ => continue,
        };
        let number = |a: &&str| match keyword {
            "illum" => a.parse::<u8>().is_ok(),
            _ => a.parse::<f32>().is_ok_and(f32::is_finite),
        };
        let bad = args.len() < want || !args[..want].iter().all(number);
        if bad {
            return Err((n + 1, format!("`{keyword}` needs {what}, found `{}`", args.join(" "))));
        }
    }
    Ok(())
}

fn mtl_file_name(obj: &str) -> Option<String> {
    obj.lines().find_map(|l| l.trim_start().strip_prefix("mtllib").map(|s| s.trim().to_string()))
}

fn convert_material(m: &tobj::Material) -> Result<Material, String> {
    let unit = |name: &str, v: Option<[f32; 3]>, default: Vec3| match v {
        None => Ok(default),
        Some(v) if v.iter().all(|c| (0.0..=1.0).contains(c)) => Ok(Vec3::from_array(v)),
        Some(v) => Err(format!("{name} {v:?} is out of range; allowed: each channel in [0, 1]")),
    };
    let shininess = m.shininess.unwrap_or(DEFAULT_MATERIAL.shininess);
    if !(shininess >= 0.0 && shininess.is_finite()) {
        return Err(format!("Ns {shininess} is out of range; allowed: Ns >= 0"));
    }
    let emission = match m.emissive {
        None => Vec3::ZERO,
        Some(v) if v.iter().all(|c| *c >= 0.0 && c.is_finite()) => Vec3::from_array(v),
        Some(v) => return Err(format!("Ke {v:?} is out of range; allowed: each channel >= 0")),
    };
    Ok(Material {
        ambient: unit("Ka", m.ambient, DEFAULT_MATERIAL.ambient)?,
        diffuse: unit("Kd", m.diffuse, DEFAULT_MATERIAL.diffuse)?,
        specular: unit("Ks", m.specular, DEFAULT_MATERIAL.specular)?,
        shininess,
        emission,
        ..DEFAULT_MATERIAL
    })
}

/// Checks `v`, `vn` and `f` lines: numbers parse, face indices exist. Returns the first
/// bad line (1-based) and what is wrong with it.
fn check_lines(text: &str) -> Result<(), (usize, String)> {
    let (mut positions, mut normals, mut texcoords) = (0i64, 0i64, 0i64);
    // (line of the first corner with a normal, line of the first corner without one)
    let (mut with_normal, mut without_normal) = (None, None);
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let content = raw.split('#').next().unwrap_or("");
        let mut words = content.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        let args: Vec<&str> = words.collect();
        let numbers = |want: usize, what: &str| -> Result<(), (usize, String)> {
            if args.len() < want || args.iter().any(|a| a.parse::<f32>().map(|x| !x.is_finite()).unwrap_or(true)) {
                Err((line, format!("`{keyword}` needs {want} finite numbers ({what}), found `{}`", args.join(" "))))
            } else {
                Ok(())
            }
        };
        match keyword {
            "v" => {
                numbers(3, "x y z")?;
                positions += 1;
            }
            "vn" => {
                numbers(3, "x y z")?;
                normals += 1;
            }
            "vt" => {
                numbers(1, "u [v [w]]")?;
                texcoords += 1;
            }
            "f" => {
                if args.len() < 3 {
                    return Err((line, format!("a face needs at least 3 vertices, found {}", args.len())));
                }
                for corner in &args {
                    let has_normal = corner.split('/').nth(2).is_some_and(|n| !n.is_empty());
                    let seen = if has_normal { &mut with_normal } else { &mut without_normal };
                    seen.get_or_insert(line);
                    for (slot, (part, count, name)) in corner
                        .split('/')
                        .zip([(positions, "v"), (texcoords, "vt"), (normals, "vn")])
                        .map(|(p, (c, name))| (p, c, name))
                        .enumerate()
                    {
                        if part.is_empty() && slot > 0 {
                            continue;
                        }
                        let index: i64 = part
                            .parse()
                            .map_err(|_| (line, format!("face corner `{corner}`: `{part}` is not an index")))?;
                        let resolved = if index < 0 { count + index + 1 } else { index };
                        if index == 0 || resolved < 1 || resolved > count {
                            return Err((
                                line,
                                format!("face corner `{corner}` refers to {name} {index}, but only {count} `{name}` lines precede it"),
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    if let (Some(with), Some(without)) = (with_normal, without_normal) {
        // tobj would give the corners without a normal some other vertex's normal.
        return Err((
            with.max(without),
            format!(
                "faces mix corners with normals (v/vt/vn, first on line {with}) and without (first on line {without}); \
                 give every corner a normal, or none (normals are then generated)"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_index_names_the_line() {
        let e = check_lines("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").unwrap_err();
        assert_eq!(e.0, 4);
        assert!(e.1.contains("only 3"), "{}", e.1);
    }

    #[test]
    fn bad_number_names_the_line() {
        let e = check_lines("v 0 0 0\nv 1 zero 0\n").unwrap_err();
        assert_eq!(e.0, 2);
    }

    #[test]
    fn mixing_faces_with_and_without_normals_is_an_error() {
        let e = check_lines("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1 2 3\n").unwrap_err();
        assert_eq!(e.0, 6);
        assert!(e.1.contains("line 5") && e.1.contains("line 6"), "{}", e.1);
    }

    #[test]
    fn negative_and_slashed_indices_are_fine() {
        check_lines("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf -3//1 -2//1 -1//1\nvt 0 0\nf 1/1/1 2/1/-1 3/1/1\n")
            .unwrap();
    }
}
