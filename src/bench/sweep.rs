//! Sweeps: every combination of a few settings' values, each benchmarked, with the
//! least-squares line of cost against pixels × samples.

use std::fmt::Write as _;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::render::Renderer;
use crate::scene::Scene;
use crate::settings::Settings;

use super::run;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_fit() {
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
}
