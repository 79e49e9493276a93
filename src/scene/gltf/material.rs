//! Materials (`pbrMetallicRoughness` to Phong, as the module's documentation says),
//! their textures and samplers.

use std::collections::HashMap;

use ::gltf::texture::{MagFilter, MinFilter, WrappingMode};
use glam::Vec3;

use super::container::{self, Loaded, Uri};
use super::Ctx;
use crate::error::SceneError;
use crate::scene::texture::{Filter, Sampler, Wrap};
use crate::scene::{input, Cutout, Material, Scene, Texture, TextureMap, DEFAULT_MATERIAL};

/// Where GGX's roughness is clamped from below: a smaller one would make a highlight
/// sharper than a pixel, and an exponent beyond f32's comfort.
pub const MIN_ROUGHNESS: f32 = 0.05;

/// The file's materials and textures as they are added to the scene, each once.
#[derive(Default)]
pub struct Materials {
    /// glTF material (`None`: the default one) → scene material, and whether its back
    /// faces are culled.
    added: HashMap<Option<usize>, (u32, bool)>,
    /// (image, sampler) → scene texture; `None` where the image file is missing.
    textures: HashMap<(usize, Option<usize>), Option<u32>>,
    /// Decoded images, by glTF index; `None` where the file is missing.
    images: HashMap<usize, Option<Texture>>,
}

impl Materials {
    /// The scene material of a primitive's material (added on first use), and whether
    /// back faces are culled. A primitive without material gets [`DEFAULT_MATERIAL`],
    /// single-sided as glTF's default material is.
    pub fn get(
        &mut self,
        ctx: &mut Ctx,
        scene: &mut Scene,
        loaded: &Loaded,
        material: &::gltf::Material,
    ) -> Result<(u32, bool), SceneError> {
        if let Some(&added) = self.added.get(&material.index()) {
            return Ok(added);
        }
        let added = match material.index() {
            None => (scene.add_material(DEFAULT_MATERIAL), true),
            Some(i) => {
                let converted = self.convert(ctx, scene, loaded, material, i)?;
                (scene.add_material(converted), !material.double_sided())
            }
        };
        self.added.insert(material.index(), added);
        Ok(added)
    }

    /// `materials[i]` as a Phong material, with its maps.
    fn convert(
        &mut self,
        ctx: &mut Ctx,
        scene: &mut Scene,
        loaded: &Loaded,
        m: &::gltf::Material,
        i: usize,
    ) -> Result<Material, SceneError> {
        let at = format!("materials[{i}]");
        let pbr = m.pbr_metallic_roughness();
        let [r, g, b, alpha] = pbr.base_color_factor();
        let base =
            unit_rgb(&format!("{at}.pbrMetallicRoughness.baseColorFactor"), [r, g, b]).map_err(|e| ctx.err(e))?;
        let metallic = unit(&format!("{at}.pbrMetallicRoughness.metallicFactor"), pbr.metallic_factor())
            .map_err(|e| ctx.err(e))?;
        let roughness = unit(&format!("{at}.pbrMetallicRoughness.roughnessFactor"), pbr.roughness_factor())
            .map_err(|e| ctx.err(e))?;
        let emissive = unit_rgb(&format!("{at}.emissiveFactor"), m.emissive_factor()).map_err(|e| ctx.err(e))?;
        let strength = m.emissive_strength().unwrap_or(1.0);
        if !(strength >= 0.0 && strength.is_finite()) {
            return Err(ctx.err(format!(
                "{at}.extensions.KHR_materials_emissive_strength.emissiveStrength is {strength}; allowed: a finite \
                 number >= 0"
            )));
        }
        let mut material = phong(base, metallic, roughness);
        material.emission = emissive * strength;
        if let Some(info) = pbr.base_color_texture() {
            material.diffuse_map =
                self.map(ctx, scene, loaded, &info, &format!("{at}.pbrMetallicRoughness.baseColorTexture"))?;
        }
        if let Some(info) = m.emissive_texture() {
            material.emission_map = self.map(ctx, scene, loaded, &info, &format!("{at}.emissiveTexture"))?;
        }
        if pbr.metallic_roughness_texture().is_some() {
            ctx.tally("metallicRoughnessTexture is not read; metallicFactor and roughnessFactor are used", at.clone());
        }
        match m.alpha_mode() {
            ::gltf::material::AlphaMode::Opaque => {}
            ::gltf::material::AlphaMode::Blend => {
                ctx.tally("alphaMode BLEND is drawn opaque: a visibility buffer keeps one surface per sample", at)
            }
            ::gltf::material::AlphaMode::Mask => {
                let alpha =
                    unit(&format!("{at}.pbrMetallicRoughness.baseColorFactor[3]"), alpha).map_err(|e| ctx.err(e))?;
                let cutoff = m.alpha_cutoff().unwrap_or(0.5);
                if !(cutoff >= 0.0 && cutoff.is_finite()) {
                    return Err(ctx.err(format!("{at}.alphaCutoff is {cutoff}; allowed: a finite number >= 0")));
                }
                material.cutout = Some(Cutout { cutoff, alpha, map: material.diffuse_map });
            }
        }
        Ok(material)
    }

    /// A material's use of a texture: the scene texture of its (image, sampler) pair,
    /// and its `KHR_texture_transform`. `None` where the image file is missing (warned).
    fn map(
        &mut self,
        ctx: &mut Ctx,
        scene: &mut Scene,
        loaded: &Loaded,
        info: &::gltf::texture::Info,
        at: &str,
    ) -> Result<Option<TextureMap>, SceneError> {
        let texture = info.texture();
        let transform = info.texture_transform();
        let tex_coord = transform.as_ref().and_then(|t| t.tex_coord()).unwrap_or(info.tex_coord());
        if tex_coord != 0 {
            ctx.tally(
                "texture coordinate sets other than TEXCOORD_0 are not read; TEXCOORD_0 is used",
                format!("{at}.texCoord"),
            );
        }
        let matrix = match &transform {
            Some(t) => {
                let (offset, rotation, scale) = (t.offset(), t.rotation(), t.scale());
                if !(offset.iter().chain(&scale).all(|v| v.is_finite()) && rotation.is_finite()) {
                    return Err(ctx.err(format!(
                        "{at}.extensions.KHR_texture_transform: offset, rotation and scale must be finite"
                    )));
                }
                texture_transform(offset, rotation, scale)
            }
            None => TextureMap::IDENTITY,
        };
        let sampler = texture.sampler();
        let key = (texture.source().index(), sampler.index());
        let id = match self.textures.get(&key) {
            Some(&id) => id,
            None => {
                let id = self.image(ctx, loaded, key.0)?.map(|mut decoded| {
                    decoded.sampler = sampler_of(&sampler);
                    scene.add_texture(decoded)
                });
                self.textures.insert(key, id);
                id
            }
        };
        Ok(id.map(|texture| TextureMap { texture, transform: matrix }))
    }

    /// `images[index]` decoded, once. A missing file is a warning (and `None`); an
    /// image that does not decode is an error.
    fn image(&mut self, ctx: &mut Ctx, loaded: &Loaded, index: usize) -> Result<Option<Texture>, SceneError> {
        if let Some(decoded) = self.images.get(&index) {
            return Ok(decoded.clone());
        }
        let decoded = decode_image(ctx, loaded, index)?;
        self.images.insert(index, decoded.clone());
        Ok(decoded)
    }
}

/// Reads and decodes `images[index]`: by URI (a file beside the model, or a data URI)
/// or from a buffer view.
fn decode_image(ctx: &mut Ctx, loaded: &Loaded, index: usize) -> Result<Option<Texture>, SceneError> {
    let at = format!("images[{index}]");
    let image = &loaded.document.as_json().images[index];
    let (bytes, name) = if let Some(uri) = &image.uri {
        match container::resolve(ctx.dir, uri).map_err(|m| ctx.err(format!("{at}.uri: {m}")))? {
            Uri::Data(bytes) => (bytes, format!("{} {at}", ctx.name)),
            Uri::File(path) => {
                if std::fs::metadata(&path).is_err_and(|e| e.kind() == std::io::ErrorKind::NotFound) {
                    ctx.warn(format!(
                        "{at}.uri \"{uri}\": no such file (tried `{}`); the maps that use it are left out and their \
                         materials' factors used alone",
                        path.display()
                    ));
                    return Ok(None);
                }
                let bytes = input::read_bytes(&path, "texture", input::MAX_MESH_BYTES)
                    .map_err(|e| ctx.err(format!("{at}.uri \"{uri}\": {} (`{}`)", e.message, path.display())))?;
                ctx.add_source(path.clone(), "texture");
                (bytes, path.display().to_string())
            }
        }
    } else if let Some(view) = image.buffer_view {
        let v = view.value();
        let view =
            loaded.document.views().nth(v).ok_or_else(|| ctx.err(format!("{at}.bufferView {v} does not exist")))?;
        let data = &loaded.buffers[view.buffer().index()];
        let end = view.offset().checked_add(view.length()).filter(|&end| end <= data.len()).ok_or_else(|| {
            ctx.err(format!("{at}: bufferViews[{v}] runs past the end of buffers[{}]", view.buffer().index()))
        })?;
        (data[view.offset()..end].to_vec(), format!("{} {at}", ctx.name))
    } else {
        return Err(ctx.err(format!("{at} has neither a uri nor a bufferView; an image needs one")));
    };
    Texture::decode(&bytes, &name).map(Some).map_err(|m| ctx.err(format!("{at}: {m}")))
}

/// The Phong material of a metallic-roughness one (no maps, no emission): `k_d = k_a =
/// base`, `k_s = mix(0.04, base, metallic)`, shininess from roughness ([`shininess`]).
pub fn phong(base: Vec3, metallic: f32, roughness: f32) -> Material {
    let specular = Vec3::splat(0.04).lerp(base, metallic);
    Material::phong(base, base, specular, shininess(roughness))
}

/// The Phong exponent matching GGX at `roughness`: with `α_g = r²` (r clamped to
/// [[`MIN_ROUGHNESS`], 1]), the Blinn–Phong exponent `n = 2 / α_g² − 2`, over 4 for the
/// mirror-vector form: `max(0, n / 4)`.
pub fn shininess(roughness: f32) -> f32 {
    let alpha = roughness.clamp(MIN_ROUGHNESS, 1.0).powi(2);
    let blinn_phong = 2.0 / (alpha * alpha) - 2.0;
    (blinn_phong / 4.0).max(0.0)
}

/// `KHR_texture_transform`'s `T · R · S` as the 2×3 rows of [`TextureMap::transform`]:
/// `u' = s_x cos θ · u − s_y sin θ · v + o_x`, `v' = s_x sin θ · u + s_y cos θ · v + o_y`
/// (the extension's GLSL, whose `mat3` constructors list columns).
pub fn texture_transform(offset: [f32; 2], rotation: f32, scale: [f32; 2]) -> [[f32; 3]; 2] {
    let (sin, cos) = rotation.sin_cos();
    [[scale[0] * cos, -scale[1] * sin, offset[0]], [scale[0] * sin, scale[1] * cos, offset[1]]]
}

/// A glTF sampler as tilelight's: wraps as named; `magFilter` absent is linear;
/// `minFilter` absent is trilinear (`LINEAR_MIPMAP_LINEAR`).
pub fn sampler_of(s: &::gltf::texture::Sampler) -> Sampler {
    let wrap = |w: WrappingMode| match w {
        WrappingMode::Repeat => Wrap::Repeat,
        WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
    };
    let mag = match s.mag_filter() {
        Some(MagFilter::Nearest) => Filter::Nearest,
        Some(MagFilter::Linear) | None => Filter::Linear,
    };
    let (min, mip) = match s.min_filter() {
        Some(MinFilter::Nearest) => (Filter::Nearest, None),
        Some(MinFilter::Linear) => (Filter::Linear, None),
        Some(MinFilter::NearestMipmapNearest) => (Filter::Nearest, Some(Filter::Nearest)),
        Some(MinFilter::LinearMipmapNearest) => (Filter::Linear, Some(Filter::Nearest)),
        Some(MinFilter::NearestMipmapLinear) => (Filter::Nearest, Some(Filter::Linear)),
        Some(MinFilter::LinearMipmapLinear) | None => (Filter::Linear, Some(Filter::Linear)),
    };
    Sampler { wrap_u: wrap(s.wrap_s()), wrap_v: wrap(s.wrap_t()), mag, min, mip }
}

/// A factor glTF bounds to [0, 1].
fn unit(at: &str, v: f32) -> Result<f32, String> {
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(format!("{at} is {v}; allowed: a number from 0 to 1"))
    }
}

/// A colour glTF bounds to [0, 1] in each channel.
fn unit_rgb(at: &str, v: [f32; 3]) -> Result<Vec3, String> {
    if v.iter().all(|c| (0.0..=1.0).contains(c)) {
        Ok(Vec3::from_array(v))
    } else {
        Err(format!("{at} is {v:?}; allowed: each channel from 0 to 1"))
    }
}
