//! Textures: images decoded to RGBA8, their samplers, and their mipmaps.
//!
//! A texture's colour channels are sRGB-encoded as the image stores them (glTF 2.0 and
//! MTL colour maps are sRGB); alpha is linear. Every backend decodes a texel to linear
//! before it filters, and the mipmaps are built in linear space (`mip_chain`), then
//! stored encoded again, as an sRGB image's mipmaps are on a GPU. What every backend
//! samples is defined in docs/lighting-model.md ("Textures and vertex colours").

use std::path::Path;

use glam::{Vec2, Vec4};

/// How texture coordinates outside [0, 1] map onto the image, per axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    /// The image tiles the plane (glTF's default).
    #[default]
    Repeat,
    /// Coordinates are clamped to the edge texels' centres.
    ClampToEdge,
    /// The image tiles the plane, every other copy mirrored.
    MirroredRepeat,
}

/// How texels are combined within one mip level.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Filter {
    /// The nearest texel.
    Nearest,
    /// The four nearest texels, weighted bilinearly.
    #[default]
    Linear,
}

/// How a texture is sampled (glTF's sampler).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sampler {
    pub wrap_u: Wrap,
    pub wrap_v: Wrap,
    /// The filter where a pixel covers at most one texel (level of detail ≤ 0).
    pub mag: Filter,
    /// The filter within a level where a pixel covers more than one texel.
    pub min: Filter,
    /// Between mip levels: `None` samples level 0 only; `Some(Nearest)` the nearest
    /// level; `Some(Linear)` blends the two nearest (trilinear with `min = Linear`).
    pub mip: Option<Filter>,
}

impl Default for Sampler {
    /// Repeat on both axes, trilinear: what glTF leaves to the renderer when a texture
    /// names no sampler, and what OBJ/MTL textures get.
    fn default() -> Self {
        Sampler {
            wrap_u: Wrap::Repeat,
            wrap_v: Wrap::Repeat,
            mag: Filter::Linear,
            min: Filter::Linear,
            mip: Some(Filter::Linear),
        }
    }
}

/// A decoded image and its sampler.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Where it came from, for messages: a path, or a glTF location.
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Row-major from the image's top-left texel: RGB sRGB-encoded, alpha linear.
    pub texels: Vec<[u8; 4]>,
    pub sampler: Sampler,
}

/// Largest texture side, before the device's own limit (which the upload checks).
pub const MAX_TEXTURE_SIDE: u32 = 16384;

/// A material's use of a texture: which one, and the affine map from the mesh's texture
/// coordinates to the texture's (`KHR_texture_transform`; identity otherwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureMap {
    /// Index into [`Scene::textures`](super::Scene::textures).
    pub texture: u32,
    /// Rows of the 2×3 matrix: `uv' = [row0 · (u, v, 1), row1 · (u, v, 1)]`.
    pub transform: [[f32; 3]; 2],
}

impl TextureMap {
    pub const IDENTITY: [[f32; 3]; 2] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

    pub fn new(texture: u32) -> TextureMap {
        TextureMap { texture, transform: Self::IDENTITY }
    }

    /// The texture's coordinates at mesh coordinates `uv`.
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let [r0, r1] = self.transform;
        Vec2::new(r0[0] * uv.x + r0[1] * uv.y + r0[2], r1[0] * uv.x + r1[1] * uv.y + r1[2])
    }
}

impl Texture {
    /// Reads and decodes an image file (PNG or JPEG). The error names the file and what
    /// was wrong with it.
    pub fn open(path: &Path) -> Result<Texture, String> {
        Texture::open_with_alpha(path).map(|(t, _)| t)
    }

    /// [`Texture::open`], and whether the image has an alpha channel.
    pub fn open_with_alpha(path: &Path) -> Result<(Texture, bool), String> {
        let bytes = super::input::read_bytes(path, "texture", super::input::MAX_MESH_BYTES)
            .map_err(|e| format!("`{}`: {}", path.display(), e.message))?;
        Texture::decode_with_alpha(&bytes, &path.display().to_string())
    }

    /// Decodes an encoded image (PNG or JPEG; 8 or 16 bits; grey, grey and alpha, RGB or
    /// RGBA). 16-bit channels are rounded to 8 bits.
    pub fn decode(bytes: &[u8], name: &str) -> Result<Texture, String> {
        Texture::decode_with_alpha(bytes, name).map(|(t, _)| t)
    }

    /// [`Texture::decode`], and whether the image has an alpha channel.
    pub fn decode_with_alpha(bytes: &[u8], name: &str) -> Result<(Texture, bool), String> {
        let reader = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| format!("cannot read image `{name}`: {e}"))?;
        let format = reader
            .format()
            .ok_or_else(|| format!("`{name}` is not an image tilelight reads (its bytes are neither PNG nor JPEG)"))?;
        if !matches!(format, image::ImageFormat::Png | image::ImageFormat::Jpeg) {
            return Err(format!("`{name}` is a {format:?} image; allowed: PNG and JPEG"));
        }
        let (width, height) = reader.into_dimensions().map_err(|e| format!("cannot decode image `{name}`: {e}"))?;
        if width.max(height) > MAX_TEXTURE_SIDE {
            return Err(format!(
                "image `{name}` is {width}x{height}; allowed: at most {MAX_TEXTURE_SIDE} on each side"
            ));
        }
        let image = image::load_from_memory_with_format(bytes, format)
            .map_err(|e| format!("cannot decode image `{name}`: {e}"))?;
        let has_alpha = image.color().has_alpha();
        let rgba = image.into_rgba8();
        let texels = rgba.pixels().map(|p| p.0).collect();
        Ok((Texture { name: name.to_string(), width, height, texels, sampler: Sampler::default() }, has_alpha))
    }

    /// The same image with its grey value as alpha (and white colour): the scalar map of
    /// an image without an alpha channel (an MTL `map_d` in grey or RGB). The grey value
    /// is the Rec. 709 luma of the stored (encoded) channels, a grey image's own value.
    pub fn luma_as_alpha(&self) -> Texture {
        let luma = |t: [u8; 4]| {
            let sum = 2126 * t[0] as u32 + 7152 * t[1] as u32 + 722 * t[2] as u32;
            ((sum + 5000) / 10000) as u8
        };
        Texture {
            name: self.name.clone(),
            texels: self.texels.iter().map(|&t| [255, 255, 255, luma(t)]).collect(),
            ..self.clone()
        }
    }

    /// A texture from texels made in code (row-major from the top-left).
    pub fn from_texels(name: &str, width: u32, height: u32, texels: Vec<[u8; 4]>) -> Result<Texture, String> {
        if width == 0 || height == 0 || width.max(height) > MAX_TEXTURE_SIDE {
            return Err(format!("texture `{name}` is {width}x{height}; allowed: 1 to {MAX_TEXTURE_SIDE} on each side"));
        }
        if texels.len() as u64 != width as u64 * height as u64 {
            return Err(format!("texture `{name}`: {} texels for {width}x{height}", texels.len()));
        }
        Ok(Texture { name: name.to_string(), width, height, texels, sampler: Sampler::default() })
    }

    /// Levels the sampler uses: the full chain down to 1×1, or level 0 alone.
    pub fn level_count(&self) -> u32 {
        match self.sampler.mip {
            None => 1,
            Some(_) => 32 - self.width.max(self.height).leading_zeros(),
        }
    }

    /// Every level the sampler uses, from level 0 (the image itself) down: level `l` is
    /// `max(1, width >> l)` × `max(1, height >> l)`. Each level is the previous one
    /// filtered by an area-weighted box in linear space (a texel of level l + 1 is the
    /// mean of the level-l area it covers; for even sides, of 2×2 texels), kept in f32
    /// from level to level and encoded to sRGB 8 bits only when stored.
    pub fn mip_chain(&self) -> Vec<Level> {
        let mut levels = vec![Level { width: self.width, height: self.height, texels: self.texels.clone() }];
        let mut linear: Vec<Vec4> = self.texels.iter().map(|&t| decode_texel(t)).collect();
        let (mut w, mut h) = (self.width, self.height);
        for _ in 1..self.level_count() {
            let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
            let rows = box_resample(&linear, w as usize, h as usize, nw as usize, true);
            linear = box_resample(&rows, nw as usize, h as usize, nh as usize, false);
            (w, h) = (nw, nh);
            levels.push(Level { width: w, height: h, texels: linear.iter().map(|&c| encode_texel(c)).collect() });
        }
        levels
    }
}

/// One mip level: row-major texels, RGB sRGB-encoded, alpha linear.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<[u8; 4]>,
}

/// An 8-bit sRGB channel to linear, by the sRGB standard's formula.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear to sRGB-encoded, the inverse of [`srgb_to_linear`].
pub fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// A stored texel in linear RGBA.
pub fn decode_texel(t: [u8; 4]) -> Vec4 {
    let c = t.map(|v| v as f32 / 255.0);
    Vec4::new(srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2]), c[3])
}

fn encode_texel(c: Vec4) -> [u8; 4] {
    let q = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    [q(linear_to_srgb(c.x)), q(linear_to_srgb(c.y)), q(linear_to_srgb(c.z)), q(c.w)]
}

/// Resamples `src` (`w` × `h`) to `n` texels along one axis (`along_rows`: x, else y) by
/// an area-weighted box: output texel i averages the source span [i·s/n, (i+1)·s/n).
fn box_resample(src: &[Vec4], w: usize, h: usize, n: usize, along_rows: bool) -> Vec<Vec4> {
    let s = if along_rows { w } else { h };
    let (out_w, out_h) = if along_rows { (n, h) } else { (w, n) };
    let scale = s as f64 / n as f64;
    let mut out = vec![Vec4::ZERO; out_w * out_h];
    for i in 0..n {
        let (lo, hi) = (i as f64 * scale, (i + 1) as f64 * scale);
        let mut weights = Vec::new();
        for k in lo.floor() as usize..(hi.ceil() as usize).min(s) {
            let overlap = (hi.min(k as f64 + 1.0) - lo.max(k as f64)) / scale;
            if overlap > 0.0 {
                weights.push((k, overlap as f32));
            }
        }
        let lines = if along_rows { out_h } else { out_w };
        for line in 0..lines {
            let at = |k: usize| if along_rows { line * w + k } else { k * w + line };
            let sum: Vec4 = weights.iter().map(|&(k, wt)| src[at(k)] * wt).sum();
            let o = if along_rows { line * out_w + i } else { i * out_w + line };
            out[o] = sum;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_every_byte() {
        for b in 0..=255u8 {
            let c = srgb_to_linear(b as f32 / 255.0);
            assert_eq!((linear_to_srgb(c) * 255.0).round() as u8, b);
        }
    }

    #[test]
    fn mip_levels_halve_down_to_one_texel() {
        let t = Texture::from_texels("t", 5, 12, vec![[255, 0, 0, 255]; 60]).unwrap();
        let sizes: Vec<(u32, u32)> = t.mip_chain().iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, [(5, 12), (2, 6), (1, 3), (1, 1)]);
        // A uniform image stays uniform at every level.
        assert!(t.mip_chain().iter().all(|l| l.texels.iter().all(|&x| x == [255, 0, 0, 255])));
    }

    #[test]
    fn a_level_is_the_linear_mean_of_the_texels_it_covers() {
        // 2×2 black and white: level 1 is their mean in linear space, 0.5, encoded (188).
        let t = Texture::from_texels("t", 2, 2, vec![[0, 0, 0, 0], [255; 4], [255; 4], [0, 0, 0, 0]]).unwrap();
        let chain = t.mip_chain();
        let expected = (linear_to_srgb(0.5) * 255.0).round() as u8;
        assert_eq!(chain[1].texels, [[expected, expected, expected, 128]]);
        // An odd side: 3 texels to 1, each weighted a third.
        let t = Texture::from_texels("t", 3, 1, vec![[0, 0, 0, 255], [255; 4], [255; 4]]).unwrap();
        let v = (linear_to_srgb(2.0 / 3.0) * 255.0).round() as u8;
        assert_eq!(t.mip_chain()[1].texels, [[v, v, v, 255]]);
    }

    #[test]
    fn no_mipmaps_means_one_level() {
        let mut t = Texture::from_texels("t", 8, 8, vec![[1; 4]; 64]).unwrap();
        assert_eq!(t.level_count(), 4);
        t.sampler.mip = None;
        assert_eq!(t.mip_chain().len(), 1);
    }

    /// PNG in grey, grey and alpha, RGB and RGBA, at 8 and 16 bits, and JPEG, encoded here
    /// by the `image` crate: each decodes to the expected RGBA8 (grey spread to RGB, alpha
    /// 255 where the image has none, 16 bits rounded to 8).
    #[test]
    fn every_colour_type_and_depth_decodes_to_rgba8() {
        use image::{DynamicImage, ImageBuffer, ImageFormat};
        let encode = |image: DynamicImage, format: ImageFormat| {
            let mut bytes = std::io::Cursor::new(Vec::new());
            image.write_to(&mut bytes, format).unwrap();
            bytes.into_inner()
        };
        let cases: Vec<(&str, DynamicImage, [u8; 4])> = vec![
            ("grey 8", DynamicImage::ImageLuma8(ImageBuffer::from_pixel(3, 2, image::Luma([77]))), [77, 77, 77, 255]),
            (
                "grey+alpha 8",
                DynamicImage::ImageLumaA8(ImageBuffer::from_pixel(3, 2, image::LumaA([77, 9]))),
                [77, 77, 77, 9],
            ),
            ("rgb 8", DynamicImage::ImageRgb8(ImageBuffer::from_pixel(3, 2, image::Rgb([1, 2, 3]))), [1, 2, 3, 255]),
            (
                "rgba 8",
                DynamicImage::ImageRgba8(ImageBuffer::from_pixel(3, 2, image::Rgba([1, 2, 3, 4]))),
                [1, 2, 3, 4],
            ),
            (
                "grey 16",
                DynamicImage::ImageLuma16(ImageBuffer::from_pixel(3, 2, image::Luma([257 * 77]))),
                [77, 77, 77, 255],
            ),
            (
                "rgba 16",
                DynamicImage::ImageRgba16(ImageBuffer::from_pixel(3, 2, image::Rgba([257, 514, 771, 65535]))),
                [1, 2, 3, 255],
            ),
        ];
        for (what, image, expected) in cases {
            let t = Texture::decode(&encode(image, ImageFormat::Png), what).unwrap();
            assert_eq!((t.width, t.height), (3, 2), "{what}");
            assert!(t.texels.iter().all(|&x| x == expected), "{what}: {:?}", t.texels[0]);
        }
        // JPEG is lossy: a flat colour comes back within a few levels.
        let flat = DynamicImage::ImageRgb8(ImageBuffer::from_pixel(16, 16, image::Rgb([200, 100, 50])));
        let t = Texture::decode(&encode(flat, ImageFormat::Jpeg), "flat.jpg").unwrap();
        let close = |a: u8, b: u8| (a as i32 - b as i32).abs() <= 3;
        assert!(t.texels.iter().all(|x| close(x[0], 200) && close(x[1], 100) && close(x[2], 50) && x[3] == 255));
    }

    #[test]
    fn a_file_that_is_no_image_is_an_error_naming_it() {
        let e = Texture::decode(b"not an image at all", "wood.png").unwrap_err();
        assert!(e.contains("wood.png"), "{e}");
        let e = Texture::decode(&[0x89, b'P', b'N', b'G', 13, 10, 26, 10, 0, 0], "cut.png").unwrap_err();
        assert!(e.contains("cut.png"), "{e}");
    }
}
