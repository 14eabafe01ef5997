//! Image error against a path-traced reference, and against GPU time: RMSE and PSNR of
//! linear radiance, and mean ꟻLIP (NVIDIA's perceptual difference, through the `nv-flip`
//! crate) of the sRGB pictures, for every configuration of a sweep.

use std::path::Path;
use std::sync::Arc;

use serde::Serialize;

use crate::bench::{combinations, SweepAxis};
use crate::error::{Error, Result};
use crate::render::{linear_to_srgb8, Renderer};
use crate::scene::Scene;
use crate::settings::Settings;
use crate::vk::Device;

/// A linear RGB image.
#[derive(Clone, Debug)]
pub struct LinearImage {
    pub width: u32,
    pub height: u32,
    /// Row-major, top row first.
    pub rgb: Vec<[f32; 3]>,
}

impl LinearImage {
    /// Reads an EXR (any channel layout `image` decodes), rejecting non-finite texels.
    pub fn load_exr(path: &Path) -> Result<LinearImage> {
        let img = image::open(path).map_err(|e| Error::input(path, None, format!("not a readable EXR image: {e}")))?;
        // A reference holds linear radiance as floats. An 8- or 16-bit integer image
        // (PNG, JPEG, ...) holds display values, sRGB-encoded and clipped at 1: read as
        // radiance it would give errors of the size of the image itself.
        if !matches!(img.color(), image::ColorType::Rgb32F | image::ColorType::Rgba32F) {
            let format = image::ImageFormat::from_path(path).ok().map(|f| format!("{f:?}")).unwrap_or("unknown".into());
            return Err(Error::input(
                path,
                None,
                format!(
                    "the reference must hold linear radiance as floating-point values (an OpenEXR file such as \
                     tools/reference/ makes), but this is a {:?} image of format {format}: display values, not radiance",
                    img.color()
                ),
            ));
        }
        let rgb32 = img.to_rgb32f();
        let (width, height) = rgb32.dimensions();
        if width == 0 || height == 0 {
            return Err(Error::input(path, None, "the reference is empty (0 pixels)"));
        }
        let rgb: Vec<[f32; 3]> = rgb32.pixels().map(|p| p.0).collect();
        if let Some(i) = rgb.iter().position(|t| t.iter().any(|v| !v.is_finite())) {
            return Err(Error::input(
                path,
                None,
                format!("pixel ({}, {}) is not finite", i as u32 % width, i as u32 / width),
            ));
        }
        Ok(LinearImage { width, height, rgb })
    }

    /// The sRGB picture at `exposure`, as ssdo's display pass makes it.
    pub fn to_srgb8(&self, exposure: f32) -> Vec<u8> {
        self.rgb.iter().flat_map(|t| t.map(|v| linear_to_srgb8(v * exposure))).collect()
    }
}

/// The RGB of each texel of a read-back radiance target (three or four channels).
fn rgb_of(px: &crate::TargetPixels) -> Result<Vec<[f32; 3]>> {
    if px.channels < 3 {
        return Err(Error::Settings(format!("{} has {} channel(s), not RGB radiance", px.target.name(), px.channels)));
    }
    Ok(px.data.chunks_exact(px.channels as usize).map(|t| [t[0], t[1], t[2]]).collect())
}

/// Root-mean-square difference of linear RGB over all pixels and channels.
pub fn rmse(a: &LinearImage, b: &LinearImage) -> f64 {
    let sum: f64 =
        a.rgb.iter().zip(&b.rgb).map(|(x, y)| (0..3).map(|c| ((x[c] - y[c]) as f64).powi(2)).sum::<f64>()).sum();
    (sum / (a.rgb.len() * 3) as f64).sqrt()
}

/// PSNR in dB of an RMSE, with peak 1 (radiance that displays as white at exposure 1).
pub fn psnr(rmse: f64) -> f64 {
    if rmse <= 0.0 {
        f64::INFINITY
    } else {
        -20.0 * rmse.log10()
    }
}

/// Mean ꟻLIP of two sRGB pictures and the per-pixel error map.
pub fn flip(reference: &[u8], test: &[u8], width: u32, height: u32) -> (f32, Vec<f32>) {
    let r = nv_flip::FlipImageRgb8::with_data(width, height, reference);
    let t = nv_flip::FlipImageRgb8::with_data(width, height, test);
    let map = nv_flip::flip(r, t, nv_flip::DEFAULT_PIXELS_PER_DEGREE);
    let pool = nv_flip::FlipPool::from_image(&map);
    (pool.mean(), map.to_vec())
}

/// Writes a ꟻLIP error map with the magma colour map.
pub fn write_heatmap(path: &Path, map: &[f32], width: u32, height: u32) -> Result<()> {
    let image = nv_flip::FlipImageFloat::with_data(width, height, map);
    let colours = image.apply_color_lut(&nv_flip::magma_lut());
    let img = image::RgbImage::from_raw(width, height, colours.to_vec())
        .ok_or_else(|| Error::Settings("heat map buffer".into()))?;
    crate::write_atomically(path, |tmp| {
        img.save_with_format(tmp, image::ImageFormat::Png)
            .map_err(|e| Error::input(path, None, format!("cannot write PNG: {e}")))
    })
}

/// One configuration and its cost and error.
#[derive(Clone, Debug, Serialize)]
pub struct EvalRow {
    /// The swept (key, value) pairs.
    pub point: Vec<(String, String)>,
    pub mode: String,
    pub samples: u32,
    /// GPU time of the image: a whole frame's (only the frame's two timestamps), or
    /// with `accumulate` the sum of the accumulated frames' times
    /// (`Renderer::render_accumulated`); the median over `EvalRuns::frames` rounds
    /// that alternate the configurations (`evaluate`).
    pub frame_ms: f64,
    pub rmse: f64,
    pub psnr_db: f64,
    pub flip: f32,
    /// Pattern seeds the row averages (`seed`, `seed` + 1, ...): the RMSE and ꟻLIP
    /// above are means over them, and the ꟻLIP of the best and worst seed is kept (the
    /// time is the first seed's: the seed does not change the work).
    pub seeds: u32,
    pub flip_min: f32,
    pub flip_max: f32,
    /// On the Pareto front of (frame_ms, ꟻLIP).
    pub pareto: bool,
}

/// How `evaluate` times and repeats each configuration.
#[derive(Clone, Copy, Debug)]
pub struct EvalRuns {
    /// Timed rounds: each times every configuration once (a frame, or an accumulation),
    /// and a configuration's time is the median of its rounds.
    pub frames: u32,
    /// Untimed rounds first.
    pub warmup: u32,
    /// Sample-pattern seeds per configuration (at least 1): one seed is one draw of a
    /// random pattern, and two configurations whose error differs by less than the
    /// spread between seeds are not told apart by one draw.
    pub seeds: u32,
}

/// Renders every configuration of `axes` at the reference's size and measures it: first
/// its image with each seed (the error), then its GPU time in alternated rounds (each
/// round times every configuration once, in order), so that a drift of the machine
/// falls on all of them alike: one configuration timed minutes after another on a
/// noisy machine moved their ratio by 20 % here. `runs.warmup` rounds go untimed (the
/// shaders compile, the images are first touched), then `runs.frames` rounds are timed
/// and each configuration's time is their median; each timing follows an untimed frame
/// of the configuration (the switch rebuilds the frame). `heatmaps` receives (label,
/// error map) per configuration when given (the first seed's).
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    device: &Arc<Device>,
    scene: &Scene,
    base: &Settings,
    reference: &LinearImage,
    axes: &[SweepAxis],
    runs: EvalRuns,
    progress: &mut dyn FnMut(&str),
    heatmaps: &mut dyn FnMut(&str, &[f32]) -> Result<()>,
) -> Result<Vec<EvalRow>> {
    let mut rows = Vec::new();
    // Each configuration's settings (its first seed) and label, for the timing rounds.
    let mut configurations: Vec<(Settings, String)> = Vec::new();
    let mut renderer: Option<Renderer> = None;
    for point in combinations(axes) {
        let mut s = base.clone();
        s.output = crate::settings::Output::Final;
        // The references are Lambertian (tools/reference): the renderer's GGX lobes would
        // count as error of every mode alike, so each configuration renders without them.
        s.specular = false;
        for (k, v) in &point {
            if k == "size" {
                return Err(Error::Settings("eval renders at the reference's size: size cannot be swept".into()));
            }
            s.set(k, v).map_err(Error::Settings)?;
        }
        let label = point.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" ");
        if runs.seeds > 1 && point.iter().any(|(k, _)| k == "seed") {
            return Err(Error::Settings("eval: seed cannot be swept together with --seeds".into()));
        }
        let seeds = runs.seeds.max(1);
        let first_seed = s.seed;
        let (mut rmse_sum, mut flip_sum) = (0.0f64, 0.0f64);
        let (mut flip_min, mut flip_max) = (f32::INFINITY, f32::NEG_INFINITY);
        for k in 0..seeds {
            s.seed = first_seed.wrapping_add(k as u64);
            let (e, mean_flip) = image_error(&mut renderer, device, scene, &s, reference, &mut |map| {
                if k == 0 {
                    heatmaps(&label, map)
                } else {
                    Ok(())
                }
            })?;
            progress(&label);
            rmse_sum += e;
            flip_sum += mean_flip as f64;
            flip_min = flip_min.min(mean_flip);
            flip_max = flip_max.max(mean_flip);
        }
        s.seed = first_seed;
        let n = seeds as f64;
        let e = rmse_sum / n;
        rows.push(EvalRow {
            point,
            mode: s.mode.name().to_string(),
            samples: s.sample_count(),
            frame_ms: 0.0,
            rmse: e,
            psnr_db: psnr(e),
            flip: (flip_sum / n) as f32,
            seeds,
            flip_min,
            flip_max,
            pareto: false,
        });
        configurations.push((s, label));
    }
    if let Some(r) = renderer.as_mut() {
        let mut times: Vec<Vec<f64>> = vec![Vec::new(); configurations.len()];
        for round in 0..runs.warmup + runs.frames.max(1) {
            for ((s, label), t) in configurations.iter().zip(times.iter_mut()) {
                let ms = time_one(r, s)?;
                progress(label);
                if round >= runs.warmup {
                    t.push(ms);
                }
            }
        }
        for (row, t) in rows.iter_mut().zip(&times) {
            row.frame_ms = crate::bench::Stats::of(t).median;
        }
    }
    mark_pareto(&mut rows);
    Ok(rows)
}

/// Rounds of timing `evaluate` runs, each of them one timing per configuration: the
/// progress it reports is one tick per image and one per timing.
pub fn progress_ticks(configurations: u64, runs: EvalRuns) -> u64 {
    configurations * (u64::from(runs.seeds.max(1)) + u64::from(runs.warmup + runs.frames.max(1)))
}

/// The image of one configuration with one seed: (RMSE, mean ꟻLIP); `heatmap` receives
/// its ꟻLIP map. With `accumulate` N, the image of N frames of the resting view from a
/// fresh history.
#[allow(clippy::too_many_arguments)]
fn image_error(
    renderer: &mut Option<Renderer>,
    device: &Arc<Device>,
    scene: &Scene,
    s: &Settings,
    reference: &LinearImage,
    heatmap: &mut dyn FnMut(&[f32]) -> Result<()>,
) -> Result<(f64, f32)> {
    let (w, h) = (reference.width, reference.height);
    let r = match renderer.as_mut() {
        Some(r) => {
            r.set_settings(s)?;
            r
        }
        None => renderer.insert(Renderer::new(device.clone(), scene, s, w, h, crate::RendererOptions::default())?),
    };
    r.set_pass_timestamps(false);
    let accumulated = s.accumulate.max(1);
    if accumulated > 1 {
        r.render_accumulated(accumulated)?;
    } else {
        r.render()?;
    }
    let radiance = r.read_target(crate::render::outputs::target_in(
        crate::render::outputs::find("final").expect("the frame is an output"),
        s.mode,
    ))?;
    let test = LinearImage { width: w, height: h, rgb: rgb_of(&radiance)? };
    // The sRGB picture FLIP compares is encoded here from the read-back radiance, by
    // the same function as the reference's. The display pass's sRGB attachment is
    // encoded by the driver, and its rounding is not the exact curve: for the dim
    // sky-lit default scene at exposure 4, PBR's mean FLIP was 0.3695 to 0.3802 through
    // the attachment and is 0.3568 this way. The metric should measure the renderer, not
    // the driver. Both pictures are encoded at this configuration's exposure, so that an
    // exposure sweep compares like with like (tone is not method).
    let picture = test.to_srgb8(s.exposure);
    let reference_srgb = reference.to_srgb8(s.exposure);
    let e = rmse(reference, &test);
    let (mean_flip, map) = flip(&reference_srgb, &picture, w, h);
    heatmap(&map)?;
    Ok((e, mean_flip))
}

/// One timing of the configuration `s`, ms of GPU time, after an untimed frame of it:
/// one frame's (only its two timestamps: a moving view's frame, every pass run), or
/// with `accumulate` N the total of N accumulated frames from a fresh history, as they
/// ran (`Renderer::render_accumulated`: the view-invariant passes in the first frame
/// only, the passes after the history in the last only).
fn time_one(r: &mut Renderer, s: &Settings) -> Result<f64> {
    // Per-pass stamps are off since `image_error` made the renderer.
    r.set_settings(s)?;
    r.render()?;
    let accumulated = s.accumulate.max(1);
    Ok(if accumulated > 1 { r.render_accumulated(accumulated)?.1 } else { r.render()?.frame_ms })
}

/// Marks the rows no other row beats in both time and ꟻLIP.
pub fn mark_pareto(rows: &mut [EvalRow]) {
    let points: Vec<(f64, f32)> = rows.iter().map(|r| (r.frame_ms, r.flip)).collect();
    for (i, r) in rows.iter_mut().enumerate() {
        let (t, e) = points[i];
        r.pareto =
            !points.iter().enumerate().any(|(j, (tj, ej))| j != i && *tj <= t && *ej <= e && (*tj < t || *ej < e));
    }
}

/// The CSV of an evaluation.
pub fn csv(rows: &[EvalRow]) -> String {
    let keys: Vec<String> = rows.first().map(|r| r.point.iter().map(|(k, _)| k.clone()).collect()).unwrap_or_default();
    let mut out = keys.iter().map(|k| format!("{k},")).collect::<String>();
    out.push_str("run_mode,sample_count,frame_ms,rmse,psnr_db,flip,pareto,seeds,flip_min,flip_max\n");
    for r in rows {
        for (_, v) in &r.point {
            out.push_str(v);
            out.push(',');
        }
        out.push_str(&format!(
            "{},{},{:.3},{:.6},{:.3},{:.5},{},{},{:.5},{:.5}\n",
            r.mode, r.samples, r.frame_ms, r.rmse, r.psnr_db, r.flip, r.pareto, r.seeds, r.flip_min, r.flip_max
        ));
    }
    out
}

/// ꟻLIP against frame time, one series (colour) per mode, each point labelled with the
/// other swept settings, the Pareto front ringed.
pub fn plot(rows: &[EvalRow], path: &Path, title: &str) -> Result<()> {
    let mut series: Vec<crate::bench::Series> = Vec::new();
    for r in rows {
        let p = (r.frame_ms, r.flip as f64);
        let text: Vec<String> = r.point.iter().filter(|(k, _)| k != "mode").map(|(k, v)| format!("{k}={v}")).collect();
        let text = text.join(" ");
        match series.iter_mut().find(|s| s.label == r.mode) {
            Some(s) => {
                s.points.push(p);
                s.point_labels.push(text);
            }
            None => {
                series.push(crate::bench::Series { label: r.mode.clone(), points: vec![p], point_labels: vec![text] })
            }
        }
    }
    let front: Vec<(f64, f64)> = rows.iter().filter(|r| r.pareto).map(|r| (r.frame_ms, r.flip as f64)).collect();
    crate::bench::plot_png(
        path,
        title,
        "GPU frame ms",
        "mean FLIP against the reference",
        &series,
        &front,
        crate::bench::PlotKind::ErrorAgainstTime,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(ms: f64, flip: f32) -> EvalRow {
        EvalRow {
            point: vec![],
            mode: "ssdo".into(),
            samples: 1,
            frame_ms: ms,
            rmse: 0.0,
            psnr_db: 0.0,
            flip,
            seeds: 1,
            flip_min: flip,
            flip_max: flip,
            pareto: false,
        }
    }

    #[test]
    fn pareto_front_keeps_only_undominated_rows() {
        let mut rows = vec![row(10.0, 0.3), row(20.0, 0.2), row(25.0, 0.25), row(30.0, 0.1), row(10.0, 0.4)];
        mark_pareto(&mut rows);
        let front: Vec<bool> = rows.iter().map(|r| r.pareto).collect();
        assert_eq!(front, [true, true, false, true, false]);
    }

    #[test]
    fn identical_images_have_no_error() {
        let a = LinearImage { width: 2, height: 1, rgb: vec![[0.5, 0.2, 0.1], [1.0, 1.0, 1.0]] };
        assert_eq!(rmse(&a, &a), 0.0);
        assert!(psnr(0.0).is_infinite());
        assert!((psnr(0.1) - 20.0).abs() < 1e-9);
        let s = a.to_srgb8(1.0);
        let (mean, map) = flip(&s, &s, 2, 1);
        assert_eq!(mean, 0.0);
        assert_eq!(map.len(), 2);
    }
}
