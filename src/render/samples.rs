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

/// Roberts' R3 sequence's generalised golden ratios 1/g, 1/g², 1/g³, g = 1.2207... the
/// positive root of x⁴ = x + 1: point k of the sequence is frac(s + k·R3), three
/// dimensions that stay evenly spread for every count of points.
pub const R3: [f64; 3] = [0.819_172_513_396_164_4, 0.671_043_606_703_789_2, 0.549_700_477_901_970_4];

/// How the tile's pixels draw their offsets within each direction's stratum.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spread {
    /// Independently at random, each pixel with its own rotation: the report's pattern,
    /// and the single frame's (a lattice leaves, where the blur's box is cut, a residual
    /// periodic with the tile: docs/design/algorithm.md, "Temporal accumulation").
    Independent,
    /// With temporal accumulation: per stratum, the M² pixels take M² consecutive points
    /// of the R3 sequence (in a shuffled order, from a random start), so that together
    /// they cover the stratum's elevations, azimuths and steps evenly; frame f continues
    /// the sequence at M²·f (`frame_shift`), so that the tile's frames together are the
    /// sequence's first points, none repeated. Each pixel's own frames are the sequence
    /// at a stride of M², less even (docs/design/algorithm.md, "Temporal accumulation").
    Lattice,
}

/// Where frame `frame` continues each stratum's R3 sequence under `Spread::Lattice`
/// with a tile of `tile_pixels`: M² points a frame (0 for frame 0).
fn frame_start(frame: u64, tile_pixels: u32) -> f64 {
    // Modulo 2^24 frames (a week at 30 frames a second): k·R3 stays exact to 2^-22 in f64.
    ((frame % (1 << 24)) * tile_pixels as u64) as f64
}

/// cos θ of a direction at `u` ∈ [0, 1) within elevation stratum `i` of `phi`: sin²θ is
/// uniform over the stratum [i/phi, (i+1)/phi) (cosine-weighted directions).
pub fn elevation_cos(i: u32, u: f32, phi: u32) -> f32 {
    // sin²θ < 1 for u < 1; max() keeps the root real against rounding.
    (1.0 - (i as f32 + u) / phi.max(1) as f32).max(0.0).sqrt()
}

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

    /// Stratified, cosine-weighted directions: elevation strata by `phi`, azimuth strata
    /// by `theta`. sin²θ (θ from the normal) is uniform within each elevation stratum
    /// (Malley's method: the directions' density is cos θ / π), so each direction stands
    /// for an equal share π/N of equation 2's cosine-weighted integral ∫ cos θ dω = π.
    /// The report's directions were uniform in solid angle (cos θ uniform), each weighted
    /// by cos θ Δω: then the sum of the weights, the DO ratio's denominator, varies
    /// with the pattern (±50 % with 2 × 2 directions), and the ratio of two sums of the
    /// same samples is biased where occlusion follows the elevation (near the horizon),
    /// by more the fewer the directions: a bias no number of accumulated frames removes
    /// (2 × 2 directions over 32 frames converged 0.0004 of FLIP above 8 × 8's). With
    /// cosine-distributed directions every weight is π/N, the denominator is exact and
    /// the ratio is the mean visibility: 1 where nothing is occluded, unbiased elsewhere.
    pub fn generate(phi: u32, theta: u32, tile: u32, seed: u64, spread: Spread) -> SamplePattern {
        Self::generate_frame(phi, theta, tile, seed, spread, 0)
    }

    /// The pattern of frame `frame` of a temporal accumulation: under `Spread::Lattice`
    /// each stratum's M² points continue the R3 sequence at M²·frame, so that the tile's
    /// frames together are the sequence's first points, none repeated (the
    /// `sample_pattern` pass uploads it every frame). `Spread::Independent` has one
    /// pattern for every frame.
    pub fn generate_frame(phi: u32, theta: u32, tile: u32, seed: u64, spread: Spread, frame: u64) -> SamplePattern {
        let (phi, theta, tile) = (phi.max(1), theta.max(1), tile.max(1));
        let n = (phi * theta) as usize;
        let pixels = (tile * tile) as usize;
        let mut data = vec![[0.0f32; 4]; n * pixels];
        let mut rng = Rng::new(seed);
        let direction = |cos_t: f32, az: f32, lambda: f32| {
            let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
            [sin_t * az.cos() * lambda, sin_t * az.sin() * lambda, cos_t * lambda, lambda]
        };
        if spread == Spread::Lattice {
            let first = frame_start(frame, tile * tile);
            for i in 0..phi {
                for j in 0..theta {
                    let start = [rng.next_f32() as f64, rng.next_f32() as f64, rng.next_f32() as f64];
                    // Fisher-Yates: which point of the stratum's M² each pixel takes.
                    let mut rank: Vec<usize> = (0..pixels).collect();
                    for k in (1..pixels).rev() {
                        rank.swap(k, (rng.next_u64() % (k as u64 + 1)) as usize);
                    }
                    let layer = (i * theta + j) as usize;
                    for (p, &k) in rank.iter().enumerate() {
                        let u = [0, 1, 2].map(|d| (start[d] + (first + k as f64) * R3[d]).fract() as f32);
                        let cos_t = elevation_cos(i, u[0], phi);
                        let az = TAU * (j as f32 + u[1]) / theta as f32;
                        let lambda = MIN_STEP + (1.0 - MIN_STEP) * u[2];
                        data[layer * pixels + p] = direction(cos_t, az, lambda);
                    }
                }
            }
            return SamplePattern { tile, phi, theta, data };
        }
        for p in 0..pixels {
            // This pixel's rotation about the normal.
            let rotation = rng.next_f32() * TAU;
            for i in 0..phi {
                for j in 0..theta {
                    let cos_t = elevation_cos(i, rng.next_f32(), phi);
                    let az = rotation + TAU * (j as f32 + rng.next_f32()) / theta as f32;
                    let lambda = MIN_STEP + (1.0 - MIN_STEP) * rng.next_f32();
                    let layer = (i * theta + j) as usize;
                    data[layer * pixels + p] = direction(cos_t, az, lambda);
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
        for spread in [Spread::Independent, Spread::Lattice] {
            stratified(spread);
        }
    }

    fn stratified(spread: Spread) {
        let p = SamplePattern::generate(4, 8, 4, 7, spread);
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
                // sin²θ = 1 - cos²θ lies in its stratum [i/phi, (i+1)/phi] (the half floats of
                // the pattern aside).
                let sin2 = 1.0 - w[2] * w[2];
                let lo = stratum as f32 / 4.0;
                let hi = (stratum + 1) as f32 / 4.0;
                assert!(sin2 >= lo - 1e-4 && sin2 <= hi + 1e-4, "layer {layer}: sin² {sin2} not in [{lo}, {hi}]");
            }
        }
    }

    /// Under accumulation each stratum's offsets (where in its elevation stratum, its
    /// azimuth stratum and the step range a sample lies) are, over the tile and the
    /// frames together, the R3 sequence's first points: no point twice, and spread over
    /// the cube's cells more evenly than random points (8 frames of a 4 x 4 tile: 128
    /// points in 4^3 cells leave at most 2 empty, 8.5 on average for random points; 32
    /// frames, 512 points in 8^3 cells: at most 130, 188 for random ones; R3 from 200
    /// random starts: 2 and 114 at worst).
    #[test]
    fn the_lattice_and_its_frames_spread_each_stratum_evenly() {
        let (phi, theta, tile) = (2, 2, 4);
        let pixels = (tile * tile) as usize;
        // The offsets of the tile's pixels in frame f, read back from its directions.
        let offsets = |f: u64, layer: usize| -> Vec<[f64; 3]> {
            let p = SamplePattern::generate_frame(phi, theta, tile, 5, Spread::Lattice, f);
            let (i, j) = ((layer as u32 / theta) as f64, (layer as u32 % theta) as f64);
            (0..pixels)
                .map(|px| {
                    let [x, y, z, l] = p.data[layer * pixels + px].map(f64::from);
                    let turn = (y.atan2(x) / std::f64::consts::TAU).rem_euclid(1.0);
                    let elevation = (1.0 - (z / l) * (z / l)) * phi as f64 - i;
                    let azimuth = turn * theta as f64 - j;
                    let step = (l - MIN_STEP as f64) / (1.0 - MIN_STEP as f64);
                    [elevation, azimuth, step]
                })
                .collect()
        };
        for layer in 0..(phi * theta) as usize {
            for (frames, cells, most_empty) in [(8u64, 4usize, 2usize), (32, 8, 130)] {
                let points: Vec<[f64; 3]> = (0..frames).flat_map(|f| offsets(f, layer)).collect();
                let mut filled = vec![false; cells * cells * cells];
                for q in &points {
                    let c = q.map(|v| ((v * cells as f64) as usize).min(cells - 1));
                    filled[(c[0] * cells + c[1]) * cells + c[2]] = true;
                }
                let empty = filled.iter().filter(|f| !**f).count();
                assert!(empty <= most_empty, "layer {layer}, {frames} frames: {empty} of {} cells empty", filled.len());
                // Distinct: the pattern's half precision aside, no two points coincide.
                let mut sorted: Vec<[f64; 3]> = points.clone();
                sorted.sort_by(|a, b| a[0].total_cmp(&b[0]));
                let repeated = sorted.windows(2).any(|w| (0..3).all(|d| (w[0][d] - w[1][d]).abs() < 1e-5));
                assert!(!repeated, "layer {layer}, {frames} frames: a point repeats");
            }
        }
    }

    #[test]
    fn equation_2_weights_integrate_the_cosine() {
        // Each cosine-distributed direction has weight π/N in ∫ f(ω) cos θ dω: for f = 1
        // the weights sum to π for every pattern; for f = cos θ the estimate is ∫ cos²θ dω
        // = 2π/3 (and 8 elevation strata of 8 directions get it within 1 %).
        let p = SamplePattern::generate(8, 8, 4, 3, Spread::Independent);
        let n = p.count() as usize;
        let pixels = 16;
        let mut mean = 0.0;
        for px in 0..pixels {
            let s: f32 = (0..n)
                .map(|i| {
                    let t = p.data[i * pixels + px];
                    t[2] / t[3] * (std::f32::consts::PI / n as f32)
                })
                .sum();
            mean += s / pixels as f32;
        }
        let exact = std::f32::consts::TAU / 3.0;
        assert!((mean - exact).abs() < 0.01 * exact, "{mean} against {exact}");
    }

    #[test]
    fn pixels_of_the_tile_differ_and_seeds_repeat() {
        let a = SamplePattern::generate(2, 2, 2, 11, Spread::Independent);
        assert_ne!(a.data[0], a.data[1], "neighbouring tile pixels use different directions");
        assert_eq!(a, SamplePattern::generate(2, 2, 2, 11, Spread::Independent));
        assert_ne!(a, SamplePattern::generate(2, 2, 2, 12, Spread::Independent));
    }

    #[test]
    fn memory_does_not_depend_on_the_window() {
        let p = SamplePattern::generate(8, 8, 4, 1, Spread::Independent);
        assert_eq!(p.gpu_bytes(), 64 * 16 * 8);
    }
}
