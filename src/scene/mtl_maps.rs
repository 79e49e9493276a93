//! The texture maps of MTL materials: `map_Kd`, `map_Ka`, `map_Ks` and `map_Ke`, each a
//! file relative to its material library, and `map_d`, the alpha cutout's map (the
//! image's alpha channel where it has one, else its grey value; with `d` as the factor
//! and a cutoff of 0.5). A file that is missing is a warning (naming the
//! library, its line and the path tried) and the material keeps its factor; a file that
//! is no readable image is an error naming it. Each file is decoded once, however many
//! materials use it, and the files decode in parallel.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::{Cutout, Material, Scene, Source, TextureMap};
use crate::error::{SceneError, Warning};

/// A material library that was read: its path and text.
pub struct Library {
    pub path: PathBuf,
    pub text: String,
}

/// Which of a material's maps an MTL keyword sets.
const KEYWORDS: [&str; 5] = ["map_Kd", "map_Ka", "map_Ks", "map_Ke", "map_d"];

/// The slot of `map_d` in [`KEYWORDS`].
const ALPHA: usize = 4;

/// The cutoff of a material with `map_d`.
pub const MTL_CUTOFF: f32 = 0.5;

/// A map that one material asks for: which slot, and the file.
struct Wanted {
    material: usize,
    slot: usize,
    file: PathBuf,
    library: usize,
    line: usize,
}

/// Gives `materials` (as converted, in tobj's order) the maps their libraries name, adding
/// the textures to `scene`. `of` names the OBJ file, for the sources' roles.
pub fn apply(
    tobj_materials: &[tobj::Material],
    materials: &mut [Material],
    libraries: &[Library],
    scene: &mut Scene,
    of: &str,
) -> Result<(), SceneError> {
    let mut wanted = Vec::new();
    let definitions = definitions(libraries);
    for (index, m) in tobj_materials.iter().enumerate() {
        let Some((library, lines)) = definitions.get(m.name.as_str()) else { continue };
        let library = *library;
        for &(n, raw) in lines {
            let mut words = raw.split('#').next().unwrap_or("").split_whitespace();
            let keyword = words.next();
            if keyword == Some("map_Tr") {
                scene.warnings.push(Warning {
                    file: libraries[library].path.clone(),
                    line: Some(n),
                    message: format!(
                        "`map_Tr` of material `{}` is not read (`map_d` gives an alpha cutout); the material renders \
                         opaque",
                        m.name
                    ),
                });
                continue;
            }
            let Some(slot) = keyword.and_then(|k| KEYWORDS.iter().position(|&w| w == k)) else { continue };
            let args: Vec<&str> = words.collect();
            // Options (`-s 1 1 1`, `-o …`, `-clamp on`) come before the file name, which is last.
            let Some(name) = args.last() else { continue };
            if args.len() > 1 {
                scene.warnings.push(Warning {
                    file: libraries[library].path.clone(),
                    line: Some(n),
                    message: format!(
                        "`{}` options `{}` are not read; the map is used as if it had none",
                        KEYWORDS[slot],
                        args[..args.len() - 1].join(" ")
                    ),
                });
            }
            let dir = libraries[library].path.parent().unwrap_or(Path::new(""));
            wanted.push(Wanted { material: index, slot, file: dir.join(name), library, line: n });
        }
    }
    // Each existing file once, decoded in parallel.
    let mut files: Vec<PathBuf> = Vec::new();
    for w in &wanted {
        if w.file.is_file() && !files.contains(&w.file) {
            files.push(w.file.clone());
        }
    }
    let decoded: Vec<Result<(super::Texture, bool), String>> = {
        use rayon::prelude::*;
        files.par_iter().map(|f| super::Texture::open_with_alpha(f)).collect()
    };
    // Each file's texture, and whether its image has alpha.
    let mut index_of: HashMap<PathBuf, (u32, bool)> = HashMap::new();
    for (file, texture) in files.into_iter().zip(decoded) {
        let (texture, has_alpha) = texture.map_err(|message| SceneError { file: file.clone(), line: None, message })?;
        scene.sources.push(Source { path: file.clone(), role: format!("a texture of `{of}`") });
        index_of.insert(file, (scene.add_texture(texture), has_alpha));
    }
    // The grey value as alpha, for a `map_d` image without alpha: made once per file.
    let mut scalar_of: HashMap<PathBuf, u32> = HashMap::new();
    for w in wanted {
        let Some(&(texture, has_alpha)) = index_of.get(&w.file) else {
            scene.warnings.push(Warning {
                file: libraries[w.library].path.clone(),
                line: Some(w.line),
                message: format!(
                    "`{}` of material `{}`: no such file (tried `{}`); the material's factor is used instead",
                    KEYWORDS[w.slot],
                    tobj_materials[w.material].name,
                    w.file.display()
                ),
            });
            continue;
        };
        let m = &mut materials[w.material];
        if w.slot == ALPHA {
            let texture = match has_alpha {
                true => texture,
                false => *scalar_of.entry(w.file.clone()).or_insert_with(|| {
                    let scalar = scene.textures[texture as usize].luma_as_alpha();
                    scene.add_texture(scalar)
                }),
            };
            let dissolve = tobj_materials[w.material].dissolve.unwrap_or(1.0);
            if !(0.0..=1.0).contains(&dissolve) {
                return Err(SceneError {
                    file: libraries[w.library].path.clone(),
                    line: None,
                    message: format!(
                        "material `{}`: `d` {dissolve} is out of range; allowed: 0 to 1 (it scales `map_d`'s alpha)",
                        tobj_materials[w.material].name
                    ),
                });
            }
            m.cutout = Some(Cutout { cutoff: MTL_CUTOFF, alpha: dissolve, map: Some(TextureMap::new(texture)) });
            continue;
        }
        let map = Some(TextureMap::new(texture));
        match w.slot {
            0 => m.diffuse_map = map,
            1 => m.ambient_map = map,
            2 => m.specular_map = map,
            _ => m.emission_map = map,
        }
    }
    Ok(())
}

/// Where a material is defined: its library's index, and its lines (number, text).
type Definition<'a> = (usize, Vec<(usize, &'a str)>);

/// Each material's definition: the library that defines it (its last definition, as
/// tobj keeps it), and that definition's numbered lines (1-based), by name. One pass over
/// the libraries, so that files of many materials stay linear.
fn definitions(libraries: &[Library]) -> HashMap<&str, Definition<'_>> {
    let mut found: HashMap<&str, Definition> = HashMap::new();
    for (index, library) in libraries.iter().enumerate() {
        let mut current: Option<&str> = None;
        for (n, line) in library.text.lines().enumerate() {
            let mut words = line.split_whitespace();
            if words.next() == Some("newmtl") {
                current = words.next();
                if let Some(name) = current {
                    found.insert(name, (index, Vec::new()));
                }
                continue;
            }
            if let Some(entry) = current.and_then(|name| found.get_mut(name)) {
                entry.1.push((n + 1, line));
            }
        }
    }
    found
}
