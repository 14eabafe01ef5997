//! The sky: constant radiance or an equirectangular `.hdr` map, and its irradiance in
//! spherical harmonics (for the PBR reference shading).

use std::f32::consts::PI;
use std::path::Path;

use glam::Vec3;

use super::Files;
use crate::error::{Error, Result};

/// Largest radiance kept from a sky map: the largest finite half float, since the map
/// is stored as RGBA16F on the GPU. Brighter texels are clamped with a warning.
pub const MAX_SKY_RADIANCE: f32 = 65504.0;

/// An equirectangular radiance map, linear RGB, row 0 at the zenith (+Y).
#[derive(Clone, Debug)]
pub struct SkyMap {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub texels: Vec<[f32; 3]>,
}

/// Radiance arriving from directions no surface blocks.
#[derive(Clone, Debug)]
pub enum Sky {
    /// The same radiance from every direction (W/(sr·m²) per channel).
    Constant(Vec3),
    /// A map, multiplied by `scale`.
    Map { map: SkyMap, scale: f32 },
}

impl Sky {
    /// Whether no direction has any radiance (a constant or a scale of zero): nothing
    /// of the sky can be occluded.
    pub fn is_black(&self) -> bool {
        match self {
            Sky::Constant(c) => c.max_element() <= 0.0,
            Sky::Map { scale, .. } => *scale <= 0.0,
        }
    }

    /// Radiance from world direction `d` (unit).
    pub fn radiance(&self, d: Vec3) -> Vec3 {
        match self {
            Sky::Constant(c) => *c,
            Sky::Map { map, scale } => map.lookup(d) * *scale,
        }
    }

    /// The brightest radiance the sky sends.
    pub fn max_radiance(&self) -> f32 {
        match self {
            Sky::Constant(c) => c.max_element(),
            Sky::Map { map, scale } => map.texels.iter().map(|t| t[0].max(t[1]).max(t[2])).fold(0.0, f32::max) * scale,
        }
    }

    /// Irradiance E(n) = ∫ L(ω) max(0, n·ω) dω as 9 SH coefficients (RGB), so that
    /// E(n) = Σ c_i Y_i(n). Constant skies give E = π L exactly.
    pub fn irradiance_sh9(&self) -> [Vec3; 9] {
        match self {
            Sky::Constant(c) => {
                let mut sh = [Vec3::ZERO; 9];
                // Y_0 = 0.282095; E = π L ⇒ c_0 = π L / Y_0.
                sh[0] = *c * (PI / 0.282_095);
                sh
            }
            Sky::Map { map, scale } => {
                let mut radiance_sh = [Vec3::ZERO; 9];
                let (w, h) = (map.width as usize, map.height as usize);
                for y in 0..h {
                    let theta = (y as f32 + 0.5) / h as f32 * PI;
                    // Solid angle of one texel of this row.
                    let d_omega = (2.0 * PI / w as f32) * (PI / h as f32) * theta.sin();
                    for x in 0..w {
                        let d = SkyMap::direction(x as f32 + 0.5, y as f32 + 0.5, w as f32, h as f32);
                        let l = Vec3::from(map.texels[y * w + x]) * *scale;
                        for (i, y_i) in sh9_basis(d).iter().enumerate() {
                            radiance_sh[i] += l * (*y_i * d_omega);
                        }
                    }
                }
                // Convolution with the clamped cosine (Ramamoorthi & Hanrahan 2001).
                let band = [PI, 2.0 * PI / 3.0, PI / 4.0];
                let mut sh = radiance_sh;
                for (i, c) in sh.iter_mut().enumerate() {
                    let l = if i == 0 {
                        0
                    } else if i < 4 {
                        1
                    } else {
                        2
                    };
                    *c *= band[l];
                }
                sh
            }
        }
    }
}

/// The real SH basis up to band 2 at unit direction `d`.
pub fn sh9_basis(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282_095,
        0.488_603 * y,
        0.488_603 * z,
        0.488_603 * x,
        1.092_548 * x * y,
        1.092_548 * y * z,
        0.315_392 * (3.0 * z * z - 1.0),
        1.092_548 * x * z,
        0.546_274 * (x * x - y * y),
    ]
}

impl SkyMap {
    /// The world direction at texel coordinates (x, y) of a w×h map. u = 0.5 looks down
    /// −Z, u increases towards +X; v = 0 is the zenith (+Y).
    pub fn direction(x: f32, y: f32, w: f32, h: f32) -> Vec3 {
        let phi = (x / w - 0.5) * 2.0 * PI;
        let theta = y / h * PI;
        Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos())
    }

    /// Nearest-texel lookup in direction `d` (the inverse of [`SkyMap::direction`]).
    pub fn lookup(&self, d: Vec3) -> Vec3 {
        let d = d.normalize_or_zero();
        let u = d.x.atan2(-d.z) / (2.0 * PI) + 0.5;
        let v = d.y.clamp(-1.0, 1.0).acos() / PI;
        let x = ((u * self.width as f32) as i64).clamp(0, self.width as i64 - 1) as usize;
        let y = ((v * self.height as f32) as i64).clamp(0, self.height as i64 - 1) as usize;
        Vec3::from(self.texels[y * self.width as usize + x])
    }

    /// Loads a Radiance `.hdr` file. Texels that are NaN, infinite or negative become 0,
    /// and those above [`MAX_SKY_RADIANCE`] are clamped; either is reported once.
    pub fn load(files: &Files, path: &Path) -> Result<SkyMap> {
        let bytes = files.read(path)?;
        let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Hdr)
            .map_err(|e| Error::input(path, None, format!("not a readable Radiance .hdr image: {e}")))?;
        let rgb = img.to_rgb32f();
        let (width, height) = rgb.dimensions();
        if width == 0 || height == 0 {
            return Err(Error::input(path, None, "the sky map is empty (0 texels)"));
        }
        let mut bad = 0usize;
        let mut bright = 0usize;
        let texels = rgb
            .pixels()
            .map(|p| {
                let mut out = [0.0f32; 3];
                for (o, c) in out.iter_mut().zip(p.0) {
                    *o = if !c.is_finite() || c < 0.0 {
                        bad += 1;
                        0.0
                    } else if c > MAX_SKY_RADIANCE {
                        bright += 1;
                        MAX_SKY_RADIANCE
                    } else {
                        c
                    };
                }
                out
            })
            .collect();
        if bad > 0 {
            log::warn!("{}: {bad} texel channel(s) were NaN, infinite or negative and were set to 0", path.display());
        }
        if bright > 0 {
            log::warn!("{}: {bright} texel channel(s) exceeded {MAX_SKY_RADIANCE} and were clamped", path.display());
        }
        Ok(SkyMap { name: path.display().to_string(), width, height, texels })
    }

    /// The map and its box-filtered mip chain down to 1×1, as RGBA half-float levels.
    pub fn mip_chain(&self) -> Vec<(u32, u32, Vec<[f32; 4]>)> {
        let mut levels =
            vec![(self.width, self.height, self.texels.iter().map(|t| [t[0], t[1], t[2], 1.0]).collect::<Vec<_>>())];
        while let Some((w, h, data)) = levels.last() {
            if *w == 1 && *h == 1 {
                break;
            }
            let (nw, nh) = ((*w / 2).max(1), (*h / 2).max(1));
            let mut next = vec![[0.0f32; 4]; (nw * nh) as usize];
            for y in 0..nh {
                for x in 0..nw {
                    let mut sum = [0.0f32; 4];
                    let mut n = 0.0;
                    for dy in 0..2 {
                        for dx in 0..2 {
                            let sx = (x * 2 + dx).min(w - 1);
                            let sy = (y * 2 + dy).min(h - 1);
                            let t = data[(sy * w + sx) as usize];
                            for c in 0..4 {
                                sum[c] += t[c];
                            }
                            n += 1.0;
                        }
                    }
                    next[(y * nw + x) as usize] = sum.map(|s| s / n);
                }
            }
            levels.push((nw, nh, next));
        }
        levels
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direction_and_lookup_agree() {
        let map = SkyMap {
            name: "t".into(),
            width: 64,
            height: 32,
            texels: (0..64 * 32).map(|i| [i as f32, 0.0, 0.0]).collect(),
        };
        for (x, y) in [(3, 4), (40, 20), (63, 31), (0, 0)] {
            let d = SkyMap::direction(x as f32 + 0.5, y as f32 + 0.5, 64.0, 32.0);
            assert_eq!(map.lookup(d).x, (y * 64 + x) as f32, "texel {x},{y}");
        }
        let zenith = SkyMap::direction(10.0, 0.0, 64.0, 32.0);
        assert!((zenith - Vec3::Y).length() < 1e-5);
    }

    #[test]
    fn irradiance_of_a_uniform_map_is_pi_times_radiance() {
        let map = SkyMap { name: "u".into(), width: 64, height: 32, texels: vec![[0.5, 0.5, 0.5]; 64 * 32] };
        let sh = Sky::Map { map, scale: 2.0 }.irradiance_sh9();
        for n in [Vec3::Y, Vec3::X, -Vec3::Z, Vec3::new(1.0, 1.0, 0.0).normalize()] {
            let e: Vec3 = sh.iter().zip(sh9_basis(n)).map(|(c, y)| *c * y).sum();
            assert!((e.x - PI).abs() < 0.02, "E({n:?}) = {e:?}");
        }
        let constant = Sky::Constant(Vec3::splat(1.0)).irradiance_sh9();
        let e: Vec3 = constant.iter().zip(sh9_basis(Vec3::Y)).map(|(c, y)| *c * y).sum();
        assert!((e.x - PI).abs() < 1e-4);
    }

    #[test]
    fn mips_end_at_one_texel_and_keep_the_mean() {
        let map =
            SkyMap { name: "m".into(), width: 8, height: 4, texels: (0..32).map(|i| [i as f32, 1.0, 2.0]).collect() };
        let chain = map.mip_chain();
        let last = chain.last().unwrap();
        assert_eq!((last.0, last.1), (1, 1));
        assert!((last.2[0][0] - 15.5).abs() < 1e-4);
    }
}
