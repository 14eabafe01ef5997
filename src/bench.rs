//! The benchmark: GPU time per pass and per frame from timestamp queries, memory of
//! every image and buffer, sweeps over settings, and the cost model fitted to them.

use std::fmt::Write as _;
use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::render::{LeftOut, Renderer};
use crate::scene::Scene;
use crate::settings::Settings;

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
        if values.is_empty() {
            return Stats::default();
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
        Stats { median, min: v[0], max: v[n - 1] }
    }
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

/// Everything `ssdo bench` reports; `--json` writes exactly this (schema in the README).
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

/// One axis of a sweep: a setting (or `size`) and its values.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepAxis {
    pub key: String,
    pub values: Vec<String>,
}

impl SweepAxis {
    /// Parses `KEY=V1,V2,...`; each value is checked against the settings (or as WxH).
    pub fn parse(text: &str) -> Result<SweepAxis> {
        let (key, values) = text
            .split_once('=')
            .ok_or_else(|| Error::Settings(format!("--sweep expects KEY=V1,V2,..., got \"{text}\"")))?;
        let key = key.trim().to_string();
        let values: Vec<String> = values.split(',').map(|v| v.trim().to_string()).filter(|v| !v.is_empty()).collect();
        if values.is_empty() {
            return Err(Error::Settings(format!("--sweep {key}: no values")));
        }
        for v in &values {
            if key == "size" {
                parse_size(v)?;
            } else {
                Settings::default().set(&key, v).map_err(|e| Error::Settings(format!("--sweep {e}")))?;
            }
        }
        Ok(SweepAxis { key, values })
    }
}

/// `WxH` as a pair.
pub fn parse_size(text: &str) -> Result<(u32, u32)> {
    let bad = || Error::Settings(format!("size: expected WxH such as 1280x720, got \"{text}\""));
    let (w, h) = text.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 {
        return Err(Error::Settings(format!("size: {w}x{h} has no pixels; both sides must be at least 1")));
    }
    Ok((w, h))
}

/// One configuration of a sweep and what it cost.
#[derive(Clone, Debug, Serialize)]
pub struct SweepRow {
    /// The swept (key, value) pairs.
    pub point: Vec<(String, String)>,
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub frame_ms: f64,
    pub frame_ms_without_pass_timestamps: f64,
    pub ssdo_ms: Option<f64>,
    pub bounce_ms: Option<f64>,
    pub ssao_ms: Option<f64>,
    pub memory_bytes: u64,
}

/// Every combination of the axes (the first axis varies slowest).
pub fn combinations(axes: &[SweepAxis]) -> Vec<Vec<(String, String)>> {
    let mut out: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for a in axes {
        out = out
            .into_iter()
            .flat_map(|prefix| {
                a.values.iter().map(move |v| {
                    let mut p = prefix.clone();
                    p.push((a.key.clone(), v.clone()));
                    p
                })
            })
            .collect();
    }
    out
}

/// Runs every combination of `axes` on one device, `frames` timed frames each.
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    device: &std::sync::Arc<crate::vk::Device>,
    scene: &Scene,
    base: &Settings,
    size: (u32, u32),
    axes: &[SweepAxis],
    frames: u32,
    warmup: u32,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<SweepRow>> {
    let mut rows = Vec::new();
    for point in combinations(axes) {
        let mut s = base.clone();
        let mut wh = size;
        for (k, v) in &point {
            if k == "size" {
                wh = parse_size(v)?;
            } else {
                s.set(k, v).map_err(Error::Settings)?;
            }
        }
        let label = point.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" ");
        let mut r = Renderer::new(device.clone(), scene, &s, wh.0, wh.1, crate::RendererOptions::default())?;
        let report = run(&mut r, frames, warmup, true, &mut || progress(&label))?;
        let pass = |name: &str| report.passes.iter().find(|p| p.name == name).map(|p| p.median_ms);
        rows.push(SweepRow {
            point,
            width: wh.0,
            height: wh.1,
            samples: s.sample_count(),
            frame_ms: report.frame_ms.median,
            frame_ms_without_pass_timestamps: report.frame_ms_without_pass_timestamps.map(|s| s.median).unwrap_or(0.0),
            ssdo_ms: pass("ssdo"),
            bounce_ms: pass("bounce"),
            ssao_ms: pass("ssao"),
            memory_bytes: report.memory_bytes,
        });
    }
    Ok(rows)
}

/// Least-squares line y = a + b·x with its coefficient of determination.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fit {
    pub intercept: f64,
    pub slope: f64,
    pub r2: f64,
}

/// Fits `y = a + b x`; `None` with fewer than two distinct x.
pub fn fit_line(points: &[(f64, f64)]) -> Option<Fit> {
    let n = points.len() as f64;
    if points.len() < 2 {
        return None;
    }
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ss_tot: f64 = points.iter().map(|p| (p.1 - my) * (p.1 - my)).sum();
    let ss_res: f64 = points.iter().map(|p| (p.1 - intercept - slope * p.0).powi(2)).sum();
    let r2 = if ss_tot > 0.0 { 1.0 - ss_res / ss_tot } else { 1.0 };
    Some(Fit { intercept, slope, r2 })
}

/// The CSV of a sweep: one row per configuration.
pub fn sweep_csv(rows: &[SweepRow]) -> String {
    let keys: Vec<String> = rows.first().map(|r| r.point.iter().map(|(k, _)| k.clone()).collect()).unwrap_or_default();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}{}width,height,sample_count,pixels_x_samples,frame_ms,frame_ms_without_pass_timestamps,ssdo_ms,bounce_ms,ssao_ms,memory_bytes",
        keys.join(","),
        if keys.is_empty() { "" } else { "," }
    );
    let opt = |v: Option<f64>| v.map(|x| format!("{x:.3}")).unwrap_or_default();
    for r in rows {
        let values: Vec<&str> = r.point.iter().map(|(_, v)| v.as_str()).collect();
        let _ = writeln!(
            out,
            "{}{}{},{},{},{},{:.3},{:.3},{},{},{},{}",
            values.join(","),
            if values.is_empty() { "" } else { "," },
            r.width,
            r.height,
            r.samples,
            r.width as u64 * r.height as u64 * r.samples as u64,
            r.frame_ms,
            r.frame_ms_without_pass_timestamps,
            opt(r.ssdo_ms),
            opt(r.bounce_ms),
            opt(r.ssao_ms),
            r.memory_bytes
        );
    }
    out
}

/// The font every plot uses (DejaVu Sans, Bitstream Vera licence: assets/fonts).
const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Registers the plot font once.
pub fn register_plot_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; registering it can only fail on a corrupt build.
        let _ = plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, FONT);
    });
}

/// A series of (x, y) points with a legend; each point may carry a short label of its
/// own (drawn beside it where it does not overlap another).
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub point_labels: Vec<String>,
}

/// What a plot shows, which decides its y range and where its legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotKind {
    /// Times rising with the x value: the y axis starts at 0, the legend sits top left,
    /// above the cheap end of the curves.
    Cost,
    /// Error against time: the y axis spans the data (the differences matter), the legend
    /// sits top right, where a configuration that is both slow and bad would be.
    ErrorAgainstTime,
}

/// Draws line series into a PNG at `path` (written atomically), `marked` points ringed.
pub fn plot_png(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    marked: &[(f64, f64)],
    kind: PlotKind,
) -> Result<()> {
    use plotters::prelude::*;
    register_plot_font();
    let (w_img, h_img) = (960u32, 600u32);
    let mut buffer = vec![255u8; (w_img * h_img * 3) as usize];
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.points.iter().copied()).collect();
    if all.is_empty() {
        return Err(Error::Settings("nothing to plot".into()));
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in &all {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    // Margins so that single points and flat series still get a drawable range.
    let pad = |a: f64, b: f64| {
        let d = (b - a).abs().max(a.abs() * 0.1).max(1e-9);
        (a - d * 0.05, b + d * 0.05)
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = pad(if kind == PlotKind::Cost { y0.min(0.0) } else { y0 }, y1);
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w_img, h_img)).into_drawing_area();
        let draw = |e: &dyn std::fmt::Display| Error::Settings(format!("plot {}: {e}", path.display()));
        root.fill(&WHITE).map_err(|e| draw(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| draw(&e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| draw(&e))?;
        // Boxes of the point labels drawn so far, in pixels: a label that would overlap
        // one is left out (configurations that coincide would only print on each other).
        let mut taken: Vec<(i32, i32, i32, i32)> = Vec::new();
        let mut labels: Vec<((f64, f64), String)> = Vec::new();
        for (i, s) in series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            match kind {
                // Costs along a swept count: the line shows the trend.
                PlotKind::Cost => chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), color.stroke_width(2)))
                    .map_err(|e| draw(&e))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))),
                // Configurations differing in several settings: points only, no line
                // suggesting an order between them.
                PlotKind::ErrorAgainstTime => chart
                    .draw_series(s.points.iter().map(|p| Circle::new(*p, 5, color.filled())))
                    .map_err(|e| draw(&e))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 9, y), 5, color.filled())),
            };
            chart.draw_series(s.points.iter().map(|p| Circle::new(*p, 4, color.filled()))).map_err(|e| draw(&e))?;
            labels.extend(s.points.iter().zip(&s.point_labels).map(|(p, t)| (*p, t.clone())));
        }
        // Labels of the marked points first: those are the ones a reader looks up.
        labels.sort_by_key(|(p, _)| !marked.contains(p));
        for (p, text) in labels {
            let (px, py) = chart.backend_coord(&p);
            let (w, h) = (text.chars().count() as i32 * 6 + 4, 13);
            // Right of the point, or left of it where the image would cut it off.
            let x = if px + 7 + w < w_img as i32 - 4 { px + 7 } else { px - 7 - w };
            let y = py - 14;
            if taken.iter().any(|&(tx, ty, tw, th)| x < tx + tw && tx < x + w && y < ty + th && ty < y + h) {
                continue;
            }
            taken.push((x, y, w, h));
            root.draw(&Text::new(text, (x, y), ("sans-serif", 11).into_font().color(&BLACK))).map_err(|e| draw(&e))?;
        }
        if !marked.is_empty() {
            chart
                .draw_series(marked.iter().map(|p| Circle::new(*p, 8, BLACK.stroke_width(2))))
                .map_err(|e| draw(&e))?
                .label("Pareto front")
                .legend(|(x, y)| Circle::new((x + 9, y), 6, BLACK.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(match kind {
                PlotKind::Cost => SeriesLabelPosition::UpperLeft,
                PlotKind::ErrorAgainstTime => SeriesLabelPosition::UpperRight,
            })
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| draw(&e))?;
        root.present().map_err(|e| draw(&e))?;
    }
    let img = image::RgbImage::from_raw(w_img, h_img, buffer).ok_or_else(|| Error::Settings("plot buffer".into()))?;
    crate::write_atomically(path, |tmp| {
        img.save_with_format(tmp, image::ImageFormat::Png)
            .map_err(|e| Error::input(path, None, format!("cannot write PNG: {e}")))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_and_fit() {
        let s = Stats::of(&[3.0, 1.0, 2.0, 10.0]);
        assert_eq!(s, Stats { median: 2.5, min: 1.0, max: 10.0 });
        let f = fit_line(&[(1.0, 3.0), (2.0, 5.0), (3.0, 7.0)]).unwrap();
        assert!((f.slope - 2.0).abs() < 1e-12 && (f.intercept - 1.0).abs() < 1e-12 && (f.r2 - 1.0).abs() < 1e-12);
        assert!(fit_line(&[(1.0, 1.0)]).is_none());
    }

    #[test]
    fn sweep_axes_parse_and_combine() {
        let a = SweepAxis::parse("samples=4x2,4x4").unwrap();
        let b = SweepAxis::parse("size=640x360,1280x720").unwrap();
        let c = combinations(&[a, b]);
        assert_eq!(c.len(), 4);
        assert_eq!(
            c[1],
            vec![("samples".to_string(), "4x2".to_string()), ("size".to_string(), "1280x720".to_string())]
        );
        assert!(SweepAxis::parse("samples=0x0").is_err());
        assert!(SweepAxis::parse("size=0x10").is_err());
        assert!(SweepAxis::parse("nope=1").unwrap_err().to_string().contains("known settings"));
    }

    #[test]
    fn a_plot_is_written() {
        let dir = std::env::temp_dir().join(format!("ssdo-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("p.png");
        let s = [Series { label: "a".into(), points: vec![(1.0, 2.0), (2.0, 3.0)], point_labels: Vec::new() }];
        plot_png(&p, "t", "x", "y", &s, &[(2.0, 3.0)], PlotKind::Cost).unwrap();
        let img = image::open(&p).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (960, 600));
        assert!(img.pixels().any(|px| px.0 != [255, 255, 255]), "something is drawn");
    }
}
