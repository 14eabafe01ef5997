//! The benchmark: GPU time per pass and per frame from timestamp queries, memory of
//! every image and buffer (here), sweeps over settings and the cost model fitted to
//! them (`sweep`), and the plots (`plot`).

mod plot;
mod sweep;

pub use plot::{plot_png, register_plot_font, PlotKind, Series};
pub use sweep::{combinations, fit_line, parse_size, sweep, sweep_csv, Fit, SweepAxis, SweepRow};

use std::fmt::Write as _;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::render::{LeftOut, Renderer};

/// Median, minimum and maximum of a series, in milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Stats {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

impl Stats {
    /// The statistics of `values` (all zero for an empty series).
    pub fn of(values: &[f64]) -> Stats {
        let v = sorted(values);
        match (v.first(), v.last()) {
            (Some(&min), Some(&max)) => Stats { median: quantile(&v, 0.5), min, max },
            _ => Stats::default(),
        }
    }
}

/// `values` in ascending order.
fn sorted(values: &[f64]) -> Vec<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

/// The `q` quantile of ascending `sorted`, linear between its neighbours (0.5: the
/// median, the mean of the middle two for an even count); 0 for an empty series.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let at = q.clamp(0.0, 1.0) * (sorted.len() - 1) as f64;
    let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (at - lo as f64)
}

/// One pass's GPU times over the measured frames.
#[derive(Clone, Debug, Serialize)]
pub struct PassStats {
    pub name: String,
    pub median_ms: f64,
    pub min_ms: f64,
    pub max_ms: f64,
}

/// A pass left out of the frame, and why.
#[derive(Clone, Debug, Serialize)]
pub struct LeftOutJson {
    pub name: String,
    pub reason: String,
}

/// Bytes held by one image or buffer.
#[derive(Clone, Debug, Serialize)]
pub struct MemoryJson {
    pub name: String,
    pub bytes: u64,
}

/// Everything `ssdo bench` reports; `--json` writes exactly this (schema in docs/user/bench-json.md).
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    pub device: String,
    /// [width, height]
    pub size: [u32; 2],
    /// N = samplingPhi × samplingTheta.
    pub samples: u32,
    pub settings: String,
    pub frames: u32,
    pub warmup: u32,
    /// Whole-frame GPU time; with per-pass timestamps when they were on.
    pub frame_ms: Stats,
    /// Whole-frame GPU time with only the frame's two timestamps (absent when per-pass
    /// timing was not measured, the frame_ms is then already this).
    pub frame_ms_without_pass_timestamps: Option<Stats>,
    /// Per pass, in the order they ran (empty with --no-pass-timestamps).
    pub passes: Vec<PassStats>,
    pub left_out: Vec<LeftOutJson>,
    /// Total bytes of GPU memory of every image and buffer.
    pub memory_bytes: u64,
    pub memory: Vec<MemoryJson>,
}

/// Renders `warmup` frames, then `frames` timed ones, calling `progress` after each.
/// With `pass_timestamps`, the timed frames are measured twice: with a timestamp pair
/// around every pass, and with the frame's two alone (what per-pass timing costs).
pub fn run(
    renderer: &mut Renderer,
    frames: u32,
    warmup: u32,
    pass_timestamps: bool,
    progress: &mut dyn FnMut(),
) -> Result<BenchReport> {
    if frames == 0 {
        return Err(Error::Settings("--frames must be at least 1".into()));
    }
    renderer.set_pass_timestamps(pass_timestamps);
    for _ in 0..warmup {
        renderer.render()?;
        progress();
    }
    let mut frame = Vec::new();
    let mut per_pass: Vec<(String, Vec<f64>)> = Vec::new();
    for _ in 0..frames {
        let t = renderer.render()?;
        frame.push(t.frame_ms);
        for (i, (name, ms)) in t.passes.iter().enumerate() {
            if per_pass.len() <= i {
                per_pass.push((name.clone(), Vec::new()));
            }
            per_pass[i].1.push(*ms);
        }
        progress();
    }
    let without = if pass_timestamps {
        renderer.set_pass_timestamps(false);
        let mut v = Vec::new();
        for _ in 0..frames {
            v.push(renderer.render()?.frame_ms);
            progress();
        }
        renderer.set_pass_timestamps(true);
        Some(Stats::of(&v))
    } else {
        None
    };
    let memory: Vec<MemoryJson> =
        renderer.memory().into_iter().map(|(name, bytes)| MemoryJson { name, bytes }).collect();
    let (w, h) = renderer.size();
    Ok(BenchReport {
        device: renderer.device().description.clone(),
        size: [w, h],
        samples: renderer.settings().sample_count(),
        settings: renderer.settings().to_string(),
        frames,
        warmup,
        frame_ms: Stats::of(&frame),
        frame_ms_without_pass_timestamps: without,
        passes: per_pass
            .into_iter()
            .map(|(name, v)| {
                let s = Stats::of(&v);
                PassStats { name, median_ms: s.median, min_ms: s.min, max_ms: s.max }
            })
            .collect(),
        left_out: renderer
            .plan()
            .left_out
            .iter()
            .map(|LeftOut { name, reason }| LeftOutJson { name: name.clone(), reason: reason.clone() })
            .collect(),
        memory_bytes: memory.iter().map(|m| m.bytes).sum(),
        memory,
    })
}

/// Two frames timed against each other: their frames alternated, one of each in turn.
#[derive(Clone, Debug, Serialize)]
pub struct Alternated {
    /// Whole-frame GPU time of each (frame timestamps only).
    pub this_ms: Stats,
    pub against_ms: Stats,
    /// The ratio this / against of each pair of consecutive frames.
    pub ratio: Stats,
    /// The middle half of the pairs' ratios: [first quartile, third quartile].
    pub ratio_quartiles: [f64; 2],
    pub pairs: u32,
}

/// A frame on request and its whole-frame GPU time in ms: a [`Renderer`] of this process
/// (see [`renderer_frames`]), or another build of ssdo serving its frames
/// (`ssdo bench --against-binary`).
pub type TimedFrames<'a> = dyn FnMut() -> Result<f64> + 'a;

/// `renderer`'s frames for [`alternate`], with frame timestamps only (each mid-frame
/// timestamp flushes lavapipe).
pub fn renderer_frames(renderer: &mut Renderer) -> impl FnMut() -> Result<f64> + '_ {
    renderer.set_pass_timestamps(false);
    move || Ok(renderer.render()?.frame_ms)
}

/// Times `this` against `against` with their frames alternated (`warmup` of each first,
/// untimed, then `pairs` pairs): drift of a noisy machine over seconds falls on both
/// alike, and each pair's ratio is of two frames rendered back to back. Each frame
/// completes before the next is asked for (two renderers share one device and queue;
/// another process renders only when asked).
pub fn alternate(
    this: &mut TimedFrames<'_>,
    against: &mut TimedFrames<'_>,
    pairs: u32,
    warmup: u32,
    progress: &mut dyn FnMut(),
) -> Result<Alternated> {
    if pairs == 0 {
        return Err(Error::Settings("--frames must be at least 1".into()));
    }
    for _ in 0..warmup {
        this()?;
        against()?;
        progress();
    }
    let (mut a, mut b, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..pairs {
        // Which goes first alternates too, so that neither always follows the other's
        // frame (its caches, the driver's state).
        let (ta, tb) = if k % 2 == 0 {
            let ta = this()?;
            (ta, against()?)
        } else {
            let tb = against()?;
            (this()?, tb)
        };
        a.push(ta);
        b.push(tb);
        // A frame of no measured time (a timer too coarse) makes no ratio.
        if tb > 0.0 {
            ratio.push(ta / tb);
        }
        progress();
    }
    let ratios = sorted(&ratio);
    Ok(Alternated {
        this_ms: Stats::of(&a),
        against_ms: Stats::of(&b),
        ratio: Stats::of(&ratio),
        ratio_quartiles: [quantile(&ratios, 0.25), quantile(&ratios, 0.75)],
        pairs,
    })
}

impl Alternated {
    /// The comparison as printed by `ssdo bench --against`.
    pub fn table(&self, this: &str, against: &str) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "{:10} {:>10} {:>10} {:>10}  settings", "", "median ms", "min ms", "max ms");
        for (name, s, label) in [("this", self.this_ms, this), ("against", self.against_ms, against)] {
            let _ = writeln!(out, "{name:10} {:10.3} {:10.3} {:10.3}  {label}", s.median, s.min, s.max);
        }
        let _ = writeln!(
            out,
            "ratio this / against over {} alternated pairs: median {:.3} (middle half {:.3}-{:.3}, all {:.3}-{:.3})",
            self.pairs,
            self.ratio.median,
            self.ratio_quartiles[0],
            self.ratio_quartiles[1],
            self.ratio.min,
            self.ratio.max
        );
        out
    }
}

/// Bytes as KiB or MiB.
pub fn human_bytes(b: u64) -> String {
    if b >= 1 << 20 {
        format!("{:.2} MiB", b as f64 / (1u64 << 20) as f64)
    } else {
        format!("{:.1} KiB", b as f64 / 1024.0)
    }
}

impl BenchReport {
    /// The report as printed by `ssdo bench`.
    pub fn table(&self) -> String {
        let mut out = String::new();
        let width = self.passes.iter().map(|p| p.name.len()).max().unwrap_or(5).max(22);
        let _ = writeln!(
            out,
            "{} at {}x{}, N = {} samples, {} frames after {} warm-up",
            self.device, self.size[0], self.size[1], self.samples, self.frames, self.warmup
        );
        let _ = writeln!(out, "{:width$}  {:>10} {:>10} {:>10}", "pass", "median ms", "min ms", "max ms");
        for p in &self.passes {
            let _ = writeln!(out, "{:width$}  {:10.3} {:10.3} {:10.3}", p.name, p.median_ms, p.min_ms, p.max_ms);
        }
        let f = self.frame_ms;
        let label = if self.passes.is_empty() { "frame" } else { "frame (per-pass stamps)" };
        let _ = writeln!(out, "{label:width$}  {:10.3} {:10.3} {:10.3}", f.median, f.min, f.max);
        if let Some(w) = self.frame_ms_without_pass_timestamps {
            let _ = writeln!(
                out,
                "{:width$}  {:10.3} {:10.3} {:10.3}",
                "frame (frame stamps only)", w.median, w.min, w.max
            );
            if w.median > 0.0 {
                let _ = writeln!(
                    out,
                    "per-pass timing costs {:+.1} % of the frame here (each mid-frame timestamp flushes lavapipe)",
                    (f.median / w.median - 1.0) * 100.0
                );
            }
        }
        if !self.left_out.is_empty() {
            let _ = writeln!(out, "\nleft out:");
            for l in &self.left_out {
                let _ = writeln!(out, "  {:20} {}", l.name, l.reason);
            }
        }
        let _ = writeln!(out, "\nGPU memory: {} in all", human_bytes(self.memory_bytes));
        for m in &self.memory {
            let _ = writeln!(out, "  {:30} {:>12}", m.name, human_bytes(m.bytes));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_are_the_median_min_and_max() {
        let s = Stats::of(&[3.0, 1.0, 2.0, 10.0]);
        assert_eq!(s, Stats { median: 2.5, min: 1.0, max: 10.0 });
        assert_eq!(Stats::of(&[4.0, 1.0, 7.0]).median, 4.0);
        assert_eq!(Stats::of(&[]), Stats::default());
        // The quartiles of the alternated ratios: linear between neighbours.
        let v = sorted(&[5.0, 1.0, 3.0, 2.0, 4.0]);
        assert_eq!((quantile(&v, 0.25), quantile(&v, 0.75)), (2.0, 4.0));
        assert_eq!(quantile(&sorted(&[1.0, 2.0]), 0.25), 1.25);
    }
}
