//! glTF 2.0 models, as `.gltf` (JSON, with external or embedded buffers and images) or
//! `.glb` (binary), through the `gltf` crate.
//!
//! What is read: the default scene (or the first), its node hierarchy with each node's
//! world matrix baked into its meshes' positions and normals (normals through the
//! inverse transpose; a matrix of negative determinant flips the winding, so that front
//! faces stay counter-clockwise); triangle primitives, indexed or not, strips and fans
//! made triangles; `POSITION`, `NORMAL`, `TEXCOORD_0` and `COLOR_0`, sparse or not;
//! materials (below); `KHR_lights_punctual` lights and perspective cameras on nodes.
//! Triangles are grouped by whether their material is double-sided, so the model is at
//! most two parts. A mesh without normals gets smooth, area-weighted ones, welded by
//! position across the mesh's primitives.
//!
//! What is left out, with a warning: points and lines, orthographic cameras, alpha
//! (blending and cutouts are drawn opaque), texture coordinates other than the first set,
//! the metallic-roughness texture, missing image files. Skins, morph targets and
//! animations are not applied (meshes are drawn as the nodes place them); normal and
//! occlusion maps are not read.
//!
//! # From `pbrMetallicRoughness` to Phong
//!
//! With `base` = `baseColorFactor.rgb`, `m` = `metallicFactor`, `r` = `roughnessFactor`:
//!
//! - `k_d = k_a = base`; `baseColorTexture` becomes the diffuse map (which multiplies
//!   `k_a` too), with its sampler and `KHR_texture_transform`.
//! - `k_s = mix(0.04, base, m)`: the reflectance at normal incidence of the metallic
//!   workflow (4 % for a dielectric, the base colour for a metal).
//! - The shininess: `r` clamped to [0.05, 1]; GGX's `α_g = r²`; the Blinn–Phong exponent
//!   whose lobe matches GGX's near its peak is `n = 2 / α_g² − 2`; tilelight's default
//!   specular term is Phong's (the mirror vector, docs/lighting-model.md), and a Phong
//!   lobe of exponent `n / 4` matches a Blinn–Phong lobe of `n` at normal incidence
//!   (the half-vector's angle is half the mirror vector's), so `shininess = max(0, n / 4)`.
//! - `k_e = emissiveFactor × emissiveStrength` (`KHR_materials_emissive_strength`,
//!   1 without it); `emissiveTexture` becomes the emission map.
//! - `doubleSided: false`, glTF's default, culls back faces.
//!
//! What it preserves: the base colour and its texture, the hue and strength of the
//! specular highlight (coloured for metals, white and weak for dielectrics), the size of
//! the highlight as roughness sets it, emission, which faces are culled.
//!
//! What it loses: energy conservation and the Fresnel rise at grazing angles; a metal's
//! diffuse term is kept (`k_d = base`, where PBR would make it black), so metals look
//! brighter and less mirror-like; roughness and metalness vary only per material (the
//! `metallicRoughnessTexture` is not read); the base colour's alpha, normal maps and
//! occlusion maps are ignored; glTF's physical light units are taken as plain Phong
//! intensities (a light's colour × intensity).

mod accessor;
mod container;
mod geometry;
mod material;
mod punctual;
#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

use super::model::{Model, Options};
use super::{input, Scene, Source};
use crate::error::{SceneError, Warning};

/// Loads the glTF or GLB file `path`: its materials and textures into `scene`, its
/// triangles, lights and cameras into the model.
pub fn load(path: &Path, scene: &mut Scene, _options: Options) -> Result<Model, SceneError> {
    let bytes = input::read_bytes(path, "mesh", input::MAX_MESH_BYTES)?;
    let mut ctx = Ctx::new(path);
    let loaded = container::open(&mut ctx, &bytes)?;
    let placed = geometry::place_nodes(&ctx, &loaded.document)?;
    let mut materials = material::Materials::default();
    let parts = geometry::build_parts(&mut ctx, scene, &loaded, &placed, &mut materials)?;
    let lights = punctual::lights(&ctx, &placed)?;
    let cameras = punctual::cameras(&mut ctx, &loaded.document, &placed, &parts)?;
    scene.sources.push(Source { path: path.to_path_buf(), role: "a mesh of the scene".into() });
    ctx.finish(scene);
    Ok(Model { parts, lights, cameras })
}

/// What loading one file needs everywhere: where the file is, and what it has to say
/// about it so far.
pub struct Ctx<'a> {
    /// The model file.
    pub path: &'a Path,
    /// Its folder, against which relative URIs resolve.
    pub dir: &'a Path,
    /// Its file name, for the roles of the files it names.
    name: String,
    /// The files it named that were read (buffers, images), in order.
    sources: Vec<Source>,
    /// Warnings given once.
    warnings: Vec<Warning>,
    /// Warnings given once per file for all the places they concern.
    tally: Tally,
}

impl<'a> Ctx<'a> {
    fn new(path: &'a Path) -> Ctx<'a> {
        Ctx {
            path,
            dir: path.parent().unwrap_or(Path::new("")),
            name: path.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned()),
            sources: Vec::new(),
            warnings: Vec::new(),
            tally: Tally::default(),
        }
    }

    /// An error in the model file.
    pub fn err(&self, message: String) -> SceneError {
        SceneError { file: self.path.to_path_buf(), line: None, message }
    }

    /// A warning about the model file.
    pub fn warn(&mut self, message: String) {
        self.warnings.push(Warning { file: self.path.to_path_buf(), line: None, message });
    }

    /// Counts `at` (a glTF location) under the once-per-file warning `what`.
    pub fn tally(&mut self, what: &str, at: String) {
        self.tally.add(what, at);
    }

    /// Records a file the model named, as "a `what` of `model.gltf`".
    pub fn add_source(&mut self, path: PathBuf, what: &str) {
        self.sources.push(Source { path, role: format!("a {what} of `{}`", self.name) });
    }

    /// Hands the files read and the warnings to the scene.
    fn finish(self, scene: &mut Scene) {
        scene.sources.extend(self.sources);
        scene.warnings.extend(self.warnings);
        let file = self.path.to_path_buf();
        scene.warnings.extend(self.tally.messages().into_iter().map(|message| Warning {
            file: file.clone(),
            line: None,
            message,
        }));
    }
}

/// Places listed in a tallied warning before "and N more".
const LISTED_PLACES: usize = 4;

/// Warnings collected per kind, each with the places it concerns, so that a file gives
/// each kind once, however many places have it.
#[derive(Default)]
struct Tally {
    entries: Vec<(String, Vec<String>)>,
}

impl Tally {
    fn add(&mut self, what: &str, at: String) {
        match self.entries.iter_mut().find(|(w, _)| w == what) {
            Some((_, places)) => places.push(at),
            None => self.entries.push((what.to_string(), vec![at])),
        }
    }

    /// One message per kind: "`what` (at `a`, `b` and 3 more: 5 in all)".
    fn messages(self) -> Vec<String> {
        (self.entries.into_iter())
            .map(|(what, places)| {
                let n = places.len();
                let mut listed = places[..n.min(LISTED_PLACES)].join(", ");
                if n > LISTED_PLACES {
                    listed.push_str(&format!(" and {} more", n - LISTED_PLACES));
                }
                format!("{what} ({listed}: {n} in all)")
            })
            .collect()
    }
}
