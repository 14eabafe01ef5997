//! The sample-direction array (report §2.1 step 3, §2.2.2): one layer per sample i,
//! holding λ_i·ω_i in the tangent frame of the normal (z = n), for each pixel of an
//! M×M interleaved tile. Every tile pixel has its own rotation about the normal and its
//! own jitter, so neighbouring pixels use different directions and the geometry-aware
//! blur over an M×M footprint averages M²·N directions. The array's size depends on M
//! and N only, not on the window.

use std::f32::consts::TAU;

/// SplitMix64: a small, fast, well-distributed generator; enough for jitter.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// The smallest step length, as a fraction of r_max. A sample at λ = 0 would sit on P
/// itself and could never find an occluder; 5 % keeps every sample informative.
pub const MIN_STEP: f32 = 0.05;

/// The pattern as uploaded: `data[(layer * tile + y) * tile + x]` = (λω.xyz, λ).
#[derive(Clone, Debug, PartialEq)]
pub struct SamplePattern {
    pub tile: u32,
    pub phi: u32,
    pub theta: u32,
    pub data: Vec<[f32; 4]>,
}

impl SamplePattern {
    /// Number of directions N = samplingPhi × samplingTheta.
    pub fn count(&self) -> u32 {
        self.phi * self.theta
    }

    /// Stratified directions: elevation strata by `phi`, azimuth strata by `theta`.
    /// cos θ (θ from the normal) is uniform within each elevation stratum, so each
    /// direction stands for an equal solid angle Δω = 2π/N of the hemisphere, as
    /// equation 2 assumes.
    pub fn generate(phi: u32, theta: u32, tile: u32, seed: u64) -> SamplePattern {
        let (phi, theta, tile) = (phi.max(1), theta.max(1), tile.max(1));
        let n = (phi * theta) as usize;
        let pixels = (tile * tile) as usize;
        let mut data = vec![[0.0f32; 4]; n * pixels];
        let mut rng = Rng::new(seed);
        for p in 0..pixels {
            // This pixel's rotation about the normal.
            let rotation = rng.next_f32() * TAU;
            for i in 0..phi {
                for j in 0..theta {
                    let cos_t = 1.0 - (i as f32 + rng.next_f32()) / phi as f32;
                    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
                    let az = rotation + TAU * (j as f32 + rng.next_f32()) / theta as f32;
                    let lambda = MIN_STEP + (1.0 - MIN_STEP) * rng.next_f32();
                    let w = [sin_t * az.cos(), sin_t * az.sin(), cos_t];
                    let layer = (i * theta + j) as usize;
                    data[layer * pixels + p] = [w[0] * lambda, w[1] * lambda, w[2] * lambda, lambda];
                }
            }
        }
        SamplePattern { tile, phi, theta, data }
    }

    /// Bytes of the GPU array (RGBA16F).
    pub fn gpu_bytes(&self) -> u64 {
        self.data.len() as u64 * 8
    }

    /// The layer data as half floats, layer after layer.
    pub fn as_half(&self) -> Vec<half::f16> {
        self.data.iter().flatten().map(|x| half::f16::from_f32(*x)).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_are_unit_hemispherical_and_stratified() {
        let p = SamplePattern::generate(4, 8, 4, 7);
        assert_eq!(p.data.len(), 32 * 16);
        let pixels = 16;
        for layer in 0..32usize {
            let stratum = layer as u32 / 8;
            for px in 0..pixels {
                let [x, y, z, l] = p.data[layer * pixels + px];
                assert!((MIN_STEP..=1.0).contains(&l), "lambda {l}");
                let w = [x / l, y / l, z / l];
                let len = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
                assert!((len - 1.0).abs() < 1e-4, "|w| = {len}");
                assert!(w[2] >= 0.0, "above the tangent plane");
                // cos θ lies in its stratum [1 - (i+1)/phi, 1 - i/phi].
                let lo = 1.0 - (stratum + 1) as f32 / 4.0;
                let hi = 1.0 - stratum as f32 / 4.0;
                assert!(w[2] >= lo - 1e-5 && w[2] <= hi + 1e-5, "layer {layer}: cos {} not in [{lo}, {hi}]", w[2]);
            }
        }
    }

    #[test]
    fn equation_2_weights_integrate_the_cosine() {
        // Σ cos θ_i Δω over the N directions estimates ∫ cos θ dω = π.
        let p = SamplePattern::generate(8, 8, 4, 3);
        let n = p.count() as usize;
        let pixels = 16;
        let mut mean = 0.0;
        for px in 0..pixels {
            let s: f32 = (0..n)
                .map(|i| {
                    let t = p.data[i * pixels + px];
                    t[2] / t[3] * (TAU / n as f32)
                })
                .sum();
            mean += s / pixels as f32;
        }
        assert!((mean - std::f32::consts::PI).abs() < 0.02, "{mean}");
    }

    #[test]
    fn pixels_of_the_tile_differ_and_seeds_repeat() {
        let a = SamplePattern::generate(2, 2, 2, 11);
        assert_ne!(a.data[0], a.data[1], "neighbouring tile pixels use different directions");
        assert_eq!(a, SamplePattern::generate(2, 2, 2, 11));
        assert_ne!(a, SamplePattern::generate(2, 2, 2, 12));
    }

    #[test]
    fn memory_does_not_depend_on_the_window() {
        let p = SamplePattern::generate(8, 8, 4, 1);
        assert_eq!(p.gpu_bytes(), 64 * 16 * 8);
    }
}
