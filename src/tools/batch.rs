//! Many views of one scene in one run: the scene file's cameras, a turntable around the
//! first one, output paths that name each view, and shards that split a batch over
//! processes with no coordination.
//!
//! Every view of a batch has an index (its place in the whole batch, before sharding) and
//! a name; an output path pattern puts either into the file name, so that the files of
//! different views, and of different shards, never collide.

use std::path::PathBuf;

use glam::{Quat, Vec3};

use crate::error::{Error, Result};
use crate::scene::{Camera, NamedCamera, Scene, View};

/// One view of a batch.
#[derive(Clone, Debug)]
pub struct BatchView {
    /// Its place in the whole batch (the scene's cameras, then the turntable), from 0.
    pub index: usize,
    pub name: String,
    pub view: View,
}

/// The scene file's cameras in order (or the scene's one camera, named `camera`), then
/// `turntable` views orbiting the first camera's target (see [`turntable`]), all at the
/// scene's image size.
pub fn views(scene: &Scene, turntable: u32) -> Vec<BatchView> {
    let mut cameras = scene.views.clone();
    if cameras.is_empty() {
        cameras.push(NamedCamera { name: "camera".into(), camera: scene.camera });
    }
    let orbit = self::turntable(&cameras[0].camera, turntable);
    cameras
        .into_iter()
        .chain(orbit)
        .enumerate()
        .map(|(index, c)| BatchView {
            index,
            name: c.name,
            view: View { camera: c.camera, width: scene.width, height: scene.height },
        })
        .collect()
}

/// `n` cameras orbiting `camera`'s target: the eye turned about the axis through the
/// target along `up`, by 360°·k/n for k = 0 … n − 1, so that each keeps the first
/// camera's distance from the target and its height along `up`. Named `turntable-K`,
/// K zero-padded to the digits of n − 1.
pub fn turntable(camera: &Camera, n: u32) -> Vec<NamedCamera> {
    let axis = camera.up.normalize();
    let digits = n.saturating_sub(1).max(1).ilog10() as usize + 1;
    (0..n)
        .map(|k| {
            let turn = Quat::from_axis_angle(axis, std::f32::consts::TAU * k as f32 / n as f32);
            let eye: Vec3 = camera.target + turn * (camera.eye - camera.target);
            NamedCamera { name: format!("turntable-{k:0digits$}"), camera: Camera { eye, ..*camera } }
        })
        .collect()
}

/// Shard `k` of `n`: the views whose index is ≡ k (mod n).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// The whole batch.
    pub const ALL: Shard = Shard { k: 0, n: 1 };

    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k
    }
}

impl std::str::FromStr for Shard {
    type Err = String;

    /// `K/N` with 0 ≤ K < N.
    fn from_str(s: &str) -> std::result::Result<Shard, String> {
        let parse = |part: &str| part.trim().parse::<usize>().ok();
        match s.split_once('/').map(|(k, n)| (parse(k), parse(n))) {
            Some((Some(k), Some(n))) if n >= 1 && k < n => Ok(Shard { k, n }),
            _ => Err(format!("`{s}` is not a shard; allowed: K/N with 0 <= K < N, e.g. 0/4")),
        }
    }
}

/// An output path in which `{name}` stands for the view's name and `{index}` (or
/// `{index:0W}`, zero-padded to W digits) for its index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputPattern {
    text: String,
}

impl OutputPattern {
    /// Checks the placeholders: anything else between braces is an error that lists them.
    pub fn new(text: &str) -> Result<OutputPattern> {
        let pattern = OutputPattern { text: text.to_string() };
        pattern.expand("x", 0)?;
        Ok(pattern)
    }

    /// Whether the pattern names each view's file differently.
    pub fn varies(&self) -> bool {
        self.expand("a", 0).ok() != self.expand("b", 1).ok()
    }

    /// The path of view `index`, named `name`.
    pub fn expand(&self, name: &str, index: usize) -> Result<PathBuf> {
        let bad = |what: &str| {
            Error::Usage(format!(
                "output path `{}`: {what}; allowed placeholders: {{name}}, {{index}}, {{index:04}} (zero-padded \
                 to 4 digits)",
                self.text
            ))
        };
        let mut out = String::new();
        let mut rest = self.text.as_str();
        while let Some(open) = rest.find('{') {
            out.push_str(&rest[..open]);
            let close = rest[open..].find('}').ok_or_else(|| bad("a `{` is not closed"))? + open;
            match &rest[open + 1..close] {
                "name" => out.push_str(name),
                "index" => out.push_str(&index.to_string()),
                spec => match spec.strip_prefix("index:0").and_then(|w| w.parse::<usize>().ok()) {
                    Some(width) if width <= 20 => out.push_str(&format!("{index:0width$}")),
                    _ => return Err(bad(&format!("`{{{spec}}}` is not a placeholder"))),
                },
            }
            rest = &rest[close + 1..];
        }
        if rest.contains('}') {
            return Err(bad("a `}` has no `{`"));
        }
        out.push_str(rest);
        Ok(PathBuf::from(out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn patterns_put_name_and_index_into_the_path() {
        let p = OutputPattern::new("out/{name}-{index:04}.png").unwrap();
        assert_eq!(p.expand("side", 7).unwrap(), PathBuf::from("out/side-0007.png"));
        assert!(p.varies());
        assert_eq!(OutputPattern::new("{index}").unwrap().expand("a", 12).unwrap(), PathBuf::from("12"));
        assert!(!OutputPattern::new("out.png").unwrap().varies());
        for bad in ["{nam}.png", "{index:4}.png", "{name.png", "a}.png"] {
            let e = OutputPattern::new(bad).unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains("{name}"), "{e}");
        }
    }

    #[test]
    fn shards_split_indices_without_overlap() {
        let shards: Vec<Shard> = (0..3).map(|k| format!("{k}/3").parse().unwrap()).collect();
        for i in 0..30 {
            assert_eq!(shards.iter().filter(|s| s.contains(i)).count(), 1);
        }
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(bad.parse::<Shard>().unwrap_err().contains("K/N"), "{bad}");
        }
    }

    #[test]
    fn a_turntable_keeps_distance_and_height() {
        let camera = Camera { eye: Vec3::new(3.0, 2.0, 4.0), target: Vec3::new(0.0, 1.0, 0.0), ..Camera::default() };
        let views = turntable(&camera, 12);
        assert_eq!(views.len(), 12);
        assert_eq!((views[0].name.as_str(), views[11].name.as_str()), ("turntable-00", "turntable-11"));
        for v in &views {
            let d = v.camera.eye - camera.target;
            assert!((d.length() - (camera.eye - camera.target).length()).abs() < 1e-5);
            assert!((v.camera.eye.y - camera.eye.y).abs() < 1e-5, "height along up");
        }
        // A quarter turn about +y takes +z to +x (right-handed).
        let quarter = views[3].camera.eye - camera.target;
        assert!((quarter - Vec3::new(4.0, 1.0, -3.0)).length() < 1e-4, "{quarter}");
    }
}
