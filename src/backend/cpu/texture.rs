//! Textures and vertex colours in f64, from their definition in docs/lighting-model.md
//! ("Textures and vertex colours"): texels decoded from sRGB before filtering, Vulkan's
//! wrap modes, nearest and bilinear filters, and the level of detail from the pixel's
//! footprint in level-0 texels.

use glam::{DVec2, DVec3, DVec4};

use crate::gpu::pack::FlatScene;
use crate::scene::texture::{Filter, Level, Sampler, Wrap};
use crate::scene::{Cutout, Material, Scene, TextureMap};

/// A texture's levels, as stored (decoded texel by texel when sampled), and its sampler.
struct Levels {
    /// From level 0 down.
    levels: Vec<Level>,
    sampler: Sampler,
}

/// The scene's per-vertex texture coordinates and colours (numbered as the packed
/// vertices are), and its textures' levels.
pub struct Surfaces {
    uvs: Vec<DVec2>,
    colors: Vec<DVec4>,
    textures: Vec<Option<Levels>>,
    /// Each triangle's alpha cutout, in packed order; empty where no material has one.
    cutouts: Vec<Option<Cutout>>,
}

/// A material after its maps and the vertex colour: the factors at one point, and the
/// point's texture coordinates.
pub struct Factors {
    pub ambient: DVec3,
    pub diffuse: DVec3,
    pub specular: DVec3,
    pub emission: DVec3,
    pub uv: DVec2,
}

impl Surfaces {
    /// `used` and `chains`: the textures the scene's maps use and their mip chains, as
    /// `gpu::pack` made them for every backend.
    pub fn new(scene: &Scene, flat: &FlatScene, chains: Vec<Vec<Level>>) -> Surfaces {
        let used = &flat.textures.used;
        let mut uvs = Vec::new();
        let mut colors = Vec::new();
        for o in &scene.objects {
            let n = o.mesh.positions.len();
            match o.mesh.uvs.is_empty() {
                true => uvs.extend(std::iter::repeat_n(DVec2::ZERO, n)),
                false => uvs.extend(o.mesh.uvs.iter().map(|uv| uv.as_dvec2())),
            }
            match o.mesh.colors.is_empty() {
                true => colors.extend(std::iter::repeat_n(DVec4::ONE, n)),
                false => colors.extend(o.mesh.colors.iter().map(|c| c.as_dvec4().clamp(DVec4::ZERO, DVec4::ONE))),
            }
        }
        // The levels the GPU backends are given too (the stored texels), decoded per fetch.
        let mut textures: Vec<Option<Levels>> = (0..scene.textures.len()).map(|_| None).collect();
        for (&t, levels) in used.iter().zip(chains) {
            textures[t as usize] = Some(Levels { levels, sampler: scene.textures[t as usize].sampler });
        }
        let cutouts = match scene.materials.iter().any(|m| m.cutout.is_some()) {
            true => flat.tri_material.iter().map(|&m| scene.materials[m as usize].cutout).collect(),
            false => Vec::new(),
        };
        Surfaces { uvs, colors, textures, cutouts }
    }

    /// Whether some triangle has an alpha cutout.
    pub fn has_cutout(&self) -> bool {
        !self.cutouts.is_empty()
    }

    /// Whether triangle `t`'s alpha cutout removes its point with corner weights `w`
    /// (its vertices `corners`): alpha = the factor × the map's alpha on level 0 with the
    /// magnification filter × the interpolated vertex alpha, below the cutoff
    /// (docs/lighting-model.md, "Alpha cutout"). False for a triangle without cutout.
    pub fn cut_out(&self, t: usize, corners: [usize; 3], w: DVec3) -> bool {
        let Some(Some(c)) = self.cutouts.get(t) else { return false };
        let weights = w.to_array();
        let uv: DVec2 = corners.iter().zip(weights).map(|(&i, w)| self.uvs[i] * w).sum();
        let vertex_alpha: f64 = corners.iter().zip(weights).map(|(&i, w)| self.colors[i].w * w).sum();
        let map_alpha = c.map.and_then(|map| self.textures[map.texture as usize].as_ref().map(|l| l.base(&map, uv).w));
        c.alpha as f64 * vertex_alpha * map_alpha.unwrap_or(1.0) < c.cutoff as f64
    }

    /// The factors of material `m` at the point with corner weights `bary` of the
    /// triangle whose vertices are `corners`; `bx` and `by` are the weights where the
    /// rays through the next pixel along x and along y meet the triangle's plane (the
    /// same as `bary` for a degenerate triangle, which has no footprint).
    pub fn factors(&self, m: &Material, corners: [usize; 3], bary: DVec3, bx: DVec3, by: DVec3) -> Factors {
        let at = |w: DVec3| corners.iter().zip(w.to_array()).map(|(&i, w)| self.uvs[i] * w).sum::<DVec2>();
        let uv = at(bary);
        let (dx, dy) = (at(bx) - uv, at(by) - uv);
        let tint: DVec4 = corners.iter().zip(bary.to_array()).map(|(&i, w)| self.colors[i] * w).sum();
        let sample = |map: Option<TextureMap>| {
            map.and_then(|map| self.textures[map.texture as usize].as_ref().map(|l| l.sample(&map, uv, dx, dy)))
        };
        let kd = sample(m.diffuse_map).map_or(DVec3::ONE, |c| c.truncate());
        let ka = sample(m.ambient_map).map_or(kd, |c| c.truncate());
        let ks = sample(m.specular_map).map_or(DVec3::ONE, |c| c.truncate());
        let ke = sample(m.emission_map).map_or(DVec3::ONE, |c| c.truncate());
        Factors {
            ambient: m.ambient.as_dvec3() * ka * tint.truncate(),
            diffuse: m.diffuse.as_dvec3() * kd * tint.truncate(),
            specular: m.specular.as_dvec3() * ks,
            emission: m.emission.as_dvec3() * ke,
            uv,
        }
    }
}

/// A stored texel in linear RGBA: each byte through the sRGB standard's decoding in f64
/// (a table of the 256 values), alpha linear.
fn decode(t: [u8; 4]) -> DVec4 {
    static TABLE: std::sync::OnceLock<[f64; 256]> = std::sync::OnceLock::new();
    let table = TABLE.get_or_init(|| std::array::from_fn(|b| srgb_to_linear_f64(b as f64 / 255.0)));
    DVec4::new(table[t[0] as usize], table[t[1] as usize], table[t[2] as usize], t[3] as f64 / 255.0)
}

/// The sRGB standard's decoding, in f64.
fn srgb_to_linear_f64(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Vulkan's wrap of an integer texel coordinate into [0, n).
fn wrap(i: i64, n: i64, mode: Wrap) -> usize {
    (match mode {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::ClampToEdge => i.clamp(0, n - 1),
        Wrap::MirroredRepeat => {
            let k = i.rem_euclid(2 * n);
            if k < n {
                k
            } else {
                2 * n - 1 - k
            }
        }
    }) as usize
}

impl Levels {
    /// Level 0 at `uv` (through the map's transform) with the magnification filter: what
    /// the alpha cutout samples.
    fn base(&self, map: &TextureMap, uv: DVec2) -> DVec4 {
        let [r0, r1] = map.transform.map(|r| r.map(|v| v as f64));
        let st = DVec2::new(r0[0] * uv.x + r0[1] * uv.y + r0[2], r1[0] * uv.x + r1[1] * uv.y + r1[2]);
        self.level(0, st, self.sampler.mag)
    }

    fn sample(&self, map: &TextureMap, uv: DVec2, dx: DVec2, dy: DVec2) -> DVec4 {
        let [r0, r1] = map.transform.map(|r| r.map(|v| v as f64));
        let st = DVec2::new(r0[0] * uv.x + r0[1] * uv.y + r0[2], r1[0] * uv.x + r1[1] * uv.y + r1[2]);
        let linear = |d: DVec2| DVec2::new(r0[0] * d.x + r0[1] * d.y, r1[0] * d.x + r1[1] * d.y);
        let size = DVec2::new(self.levels[0].width as f64, self.levels[0].height as f64);
        let rho = (linear(dx) * size).length().max((linear(dy) * size).length());
        let lambda = rho.log2();
        let q = (self.levels.len() - 1) as f64;
        let magnify = lambda.is_nan() || lambda <= 0.0;
        let lambda = if lambda.is_nan() { q } else { lambda.clamp(0.0, q) };
        let s = &self.sampler;
        if magnify || s.mip.is_none() {
            return self.level(0, st, if magnify { s.mag } else { s.min });
        }
        match s.mip {
            Some(Filter::Nearest) => self.level(((lambda + 0.5).ceil() - 1.0).max(0.0) as usize, st, s.min),
            _ => {
                let lo = lambda.floor();
                let a = self.level(lo as usize, st, s.min);
                let blend = lambda - lo;
                if blend > 0.0 {
                    a.lerp(self.level((lo as usize + 1).min(q as usize), st, s.min), blend)
                } else {
                    a
                }
            }
        }
    }

    fn level(&self, l: usize, st: DVec2, filter: Filter) -> DVec4 {
        let level = &self.levels[l];
        let (w, h) = (level.width as i64, level.height as i64);
        let texel = |x: i64, y: i64| {
            decode(level.texels[wrap(y, h, self.sampler.wrap_v) * w as usize + wrap(x, w, self.sampler.wrap_u)])
        };
        let t = st * DVec2::new(w as f64, h as f64);
        match filter {
            Filter::Nearest => texel(t.x.floor() as i64, t.y.floor() as i64),
            Filter::Linear => {
                let f = t - 0.5;
                let base = f.floor();
                let a = f - base;
                let (x, y) = (base.x as i64, base.y as i64);
                let top = texel(x, y).lerp(texel(x + 1, y), a.x);
                let bottom = texel(x, y + 1).lerp(texel(x + 1, y + 1), a.x);
                top.lerp(bottom, a.y)
            }
        }
    }
}
