//! `ssdo bench`: GPU time per pass and frame, memory, sweeps with their cost fit.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;

use super::args::{check_writable, load_scene, parse_size, progress_bar, settings_for, ticker, FrameArgs};
use ssdo::vk::{Device, DeviceOptions};
use ssdo::{Renderer, RendererOptions};

#[derive(Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    /// Image size WxH.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Timed frames.
    #[arg(long, default_value_t = 20)]
    pub frames: u32,
    /// Frames rendered first and not timed (shader compilation, caches).
    #[arg(long, default_value_t = 3)]
    pub warmup: u32,
    /// Also write the report as JSON (schema in docs/user/bench-json.md).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Time only whole frames (no timestamp between passes).
    #[arg(long)]
    pub no_pass_timestamps: bool,
    /// Sweep a setting (or `size`) over values, e.g. --sweep samples=4x2,4x4; repeatable.
    #[arg(long, value_name = "KEY=V1,V2,...")]
    pub sweep: Vec<String>,
    /// Where the sweep's CSV goes.
    #[arg(long, default_value = "bench-sweep.csv")]
    pub csv: PathBuf,
    /// Where the sweep's plot goes.
    #[arg(long, default_value = "bench-sweep.png")]
    pub plot: PathBuf,
    /// Time the frame against another: these settings (key=value, repeatable) on top of
    /// the frame's, their frames alternated in one process; prints both and the ratio of
    /// each pair (--frames pairs after --warmup of each).
    #[arg(long, value_name = "KEY=VALUE")]
    pub against: Vec<String>,
    /// Time the frame against another build of ssdo (the path of its binary): the same
    /// scene, settings and size, that process rendering its frames in turn with this
    /// one's (--frames pairs after --warmup of each), for changes that no setting
    /// switches (a shader's code). The other build must have this option too (it serves
    /// its frames through `bench --serve`).
    #[arg(long, value_name = "PATH")]
    pub against_binary: Option<PathBuf>,
    /// Serve frames to another process's `--against-binary`: print "ready", then render
    /// a frame for each line "frame" on standard input and print its GPU ms.
    #[arg(long, hide = true)]
    pub serve: bool,
}

pub fn bench(args: &BenchArgs) -> Result<()> {
    let (width, height) = parse_size(&args.size)?;
    let scene = load_scene(&args.frame)?;
    let settings = settings_for(&scene, &args.frame, None)?;
    ssdo::plan_for_scene(&scene, &settings)?;
    let axes = args.sweep.iter().map(|s| ssdo::bench::SweepAxis::parse(s)).collect::<ssdo::Result<Vec<_>>>()?;
    if let Some(j) = &args.json {
        check_writable(j)?;
    }
    if args.serve {
        return serve(&scene, &settings, width, height);
    }
    // The comparisons: other settings in this process, or another build.
    let comparing = match (args.against.is_empty(), &args.against_binary) {
        (true, None) => None,
        (false, None) => Some("--against"),
        (true, Some(_)) => Some("--against-binary"),
        (false, Some(_)) => anyhow::bail!("--against-binary and --against: one at a time"),
    };
    if let Some(flag) = comparing {
        if !axes.is_empty() {
            anyhow::bail!("{flag} and --sweep: one at a time");
        }
        if args.json.is_some() {
            anyhow::bail!("{flag} writes no JSON: time the frames alone for that");
        }
    }
    if let Some(path) = &args.against_binary {
        return against_binary(args, path, &scene, &settings, width, height);
    }
    let against = if args.against.is_empty() {
        None
    } else {
        let mut s = settings.clone();
        for a in &args.against {
            s.apply(a).map_err(|e| anyhow::anyhow!("--against {a}: {e}"))?;
        }
        ssdo::plan_for_scene(&scene, &s)?;
        Some(s)
    };
    let device = Device::new(&DeviceOptions::headless())?;
    if let Some(other) = against {
        let options = RendererOptions::default;
        let mut this = Renderer::new(device.clone(), &scene, &settings, width, height, options())?;
        let mut that = Renderer::new(device.clone(), &scene, &other, width, height, options())?;
        let report = alternated(args, &mut this, &mut ssdo::bench::renderer_frames(&mut that))?;
        drop((this, that));
        device.check_validation()?;
        print_comparison(args, &device, (width, height), &report, &args.against.join(" "), "")?;
        return Ok(());
    }
    if !axes.is_empty() {
        check_writable(&args.csv)?;
        check_writable(&args.plot)?;
        let points = ssdo::bench::combinations(&axes).len() as u64;
        let bar = progress_bar(points * (args.warmup + 2 * args.frames) as u64);
        let rows = ssdo::bench::sweep(
            &device,
            &scene,
            &settings,
            (width, height),
            &axes,
            args.frames,
            args.warmup,
            &mut ticker(&bar),
        )?;
        bar.finish_and_clear();
        print_sweep(&rows)?;
        ssdo::write_atomically(&args.csv, |tmp| {
            std::fs::write(tmp, ssdo::bench::sweep_csv(&rows))
                .map_err(|error| ssdo::Error::Io { path: args.csv.clone(), error })
        })?;
        plot_sweep(&rows, &args.plot)?;
        outln!("wrote {} and {}", args.csv.display(), args.plot.display());
        device.check_validation()?;
        return Ok(());
    }
    let mut renderer = Renderer::new(device.clone(), &scene, &settings, width, height, RendererOptions::default())?;
    let per_frame = if args.no_pass_timestamps { 1 } else { 2 };
    let bar = progress_bar((args.warmup + per_frame * args.frames) as u64);
    let report =
        ssdo::bench::run(&mut renderer, args.frames, args.warmup, !args.no_pass_timestamps, &mut || bar.inc(1))?;
    bar.finish_and_clear();
    drop(renderer);
    device.check_validation()?;
    out!("{}", report.table());
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&report).context("JSON")?;
        ssdo::write_atomically(path, |tmp| {
            std::fs::write(tmp, text.as_bytes()).map_err(|error| ssdo::Error::Io { path: path.clone(), error })
        })?;
        outln!("wrote {}", path.display());
    }
    Ok(())
}

/// `ssdo bench --against-binary`: this build's frames alternated with another build's,
/// which renders the same scene, settings and size in a process of its own (`bench
/// --serve`), one frame at a time when asked, so that the two never render at once.
fn against_binary(
    args: &BenchArgs,
    path: &Path,
    scene: &ssdo::Scene,
    settings: &ssdo::Settings,
    width: u32,
    height: u32,
) -> Result<()> {
    let mut other = OtherBuild::start(path, args)?;
    let device = Device::new(&DeviceOptions::headless())?;
    let mut this = Renderer::new(device.clone(), scene, settings, width, height, RendererOptions::default())?;
    let report = alternated(args, &mut this, &mut || other.frame())?;
    drop(this);
    other.finish()?;
    device.check_validation()?;
    print_comparison(
        args,
        &device,
        (width, height),
        &report,
        &format!("the build at {}", path.display()),
        ", against another build",
    )
}

/// This renderer's frames alternated with `against`'s, with the progress bar.
fn alternated(
    args: &BenchArgs,
    this: &mut Renderer,
    against: &mut ssdo::bench::TimedFrames<'_>,
) -> Result<ssdo::bench::Alternated> {
    let bar = progress_bar((args.warmup + args.frames) as u64);
    let report = ssdo::bench::alternate(
        &mut ssdo::bench::renderer_frames(this),
        against,
        args.frames,
        args.warmup,
        &mut || bar.inc(1),
    )?;
    bar.finish_and_clear();
    Ok(report)
}

fn print_comparison(
    args: &BenchArgs,
    device: &Device,
    (width, height): (u32, u32),
    report: &ssdo::bench::Alternated,
    against: &str,
    what: &str,
) -> Result<()> {
    outln!(
        "{} at {width}x{height}, {} pairs of frames after {} warm-up{what}",
        device.description,
        args.frames,
        args.warmup
    );
    out!("{}", report.table(&described(&args.frame), against));
    Ok(())
}

/// `ssdo bench --serve`: frames on request for another process's `--against-binary`.
fn serve(scene: &ssdo::Scene, settings: &ssdo::Settings, width: u32, height: u32) -> Result<()> {
    use std::io::{BufRead, Write};
    let device = Device::new(&DeviceOptions::headless())?;
    let mut renderer = Renderer::new(device.clone(), scene, settings, width, height, RendererOptions::default())?;
    {
        let mut frames = ssdo::bench::renderer_frames(&mut renderer);
        let mut out = std::io::stdout().lock();
        writeln!(out, "ready").and_then(|_| out.flush()).context("bench --serve: standard output")?;
        for line in std::io::stdin().lock().lines() {
            let line = line.context("bench --serve: standard input")?;
            if line.trim() != "frame" {
                anyhow::bail!("bench --serve: expected \"frame\", got \"{line}\"");
            }
            let ms = frames()?;
            writeln!(out, "{ms}").and_then(|_| out.flush()).context("bench --serve: standard output")?;
        }
    }
    drop(renderer);
    device.check_validation()?;
    Ok(())
}

/// The other build of `--against-binary`, serving frames in a process of its own. Its
/// standard error is this one's, so that what it reports (a bad flag, validation)
/// shows; it is stopped if this one fails first.
struct OtherBuild {
    path: PathBuf,
    child: std::process::Child,
    requests: Option<std::process::ChildStdin>,
    replies: std::io::BufReader<std::process::ChildStdout>,
}

impl OtherBuild {
    fn start(path: &Path, args: &BenchArgs) -> Result<OtherBuild> {
        use std::process::{Command, Stdio};
        let mut child = Command::new(path)
            .arg("bench")
            .args(frame_flags(args))
            .arg("--serve")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .with_context(|| format!("--against-binary {}: cannot run it", path.display()))?;
        let (Some(requests), Some(replies)) = (child.stdin.take(), child.stdout.take()) else {
            anyhow::bail!("--against-binary {}: no pipes to it", path.display());
        };
        let mut other = OtherBuild {
            path: path.to_path_buf(),
            child,
            requests: Some(requests),
            replies: std::io::BufReader::new(replies),
        };
        let first = other.reply().map_err(anyhow::Error::new)?;
        if first != "ready" {
            anyhow::bail!(
                "--against-binary {}: expected \"ready\" from its bench --serve, got \"{first}\"",
                path.display()
            );
        }
        Ok(other)
    }

    /// The next line it prints; its end (it stopped) says how it ended, and that a build
    /// older than `bench --serve` cannot serve.
    fn reply(&mut self) -> ssdo::Result<String> {
        use std::io::BufRead;
        let mut line = String::new();
        let read = self.replies.read_line(&mut line).map_err(|source| self.error(source))?;
        if read == 0 {
            let status = self.child.wait().map(|s| s.to_string()).unwrap_or_else(|e| e.to_string());
            return Err(self.error(std::io::Error::other(format!(
                "it stopped ({status}) before replying; a build without `bench --serve` cannot serve frames"
            ))));
        }
        Ok(line.trim().to_string())
    }

    fn error(&self, source: std::io::Error) -> ssdo::Error {
        ssdo::Error::Io { path: self.path.clone(), error: source }
    }

    /// One frame, rendered there, and its GPU ms.
    fn frame(&mut self) -> ssdo::Result<f64> {
        use std::io::Write;
        let Some(requests) = self.requests.as_mut() else {
            return Err(self.error(std::io::Error::other("already finished")));
        };
        if let Err(source) = writeln!(requests, "frame").and_then(|_| requests.flush()) {
            return Err(self.error(source));
        }
        let reply = self.reply()?;
        match reply.parse::<f64>() {
            Ok(ms) if ms.is_finite() && ms >= 0.0 => Ok(ms),
            _ => Err(self.error(std::io::Error::other(format!("expected a frame's ms, got \"{reply}\"")))),
        }
    }

    /// Closes its input, so that it checks its validation and exits; its exit status.
    fn finish(mut self) -> Result<()> {
        drop(self.requests.take());
        let status = self.child.wait().with_context(|| format!("--against-binary {}", self.path.display()))?;
        if !status.success() {
            anyhow::bail!("--against-binary {}: it failed ({status})", self.path.display());
        }
        Ok(())
    }
}

impl Drop for OtherBuild {
    fn drop(&mut self) {
        // Still running only where this process failed first: stop it rather than leave it
        // waiting on a pipe.
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// The flags that make another build render this frame: the scene, the frame's settings
/// as given and the size.
fn frame_flags(args: &BenchArgs) -> Vec<String> {
    let f = &args.frame;
    let mut out = Vec::new();
    if let Some(scene) = &f.scene {
        out.push(scene.display().to_string());
    }
    out.extend(given_flags(f).map(|(flag, value)| format!("--{flag}={value}")));
    out.extend(f.set.iter().map(|s| format!("--set={s}")));
    out.push(format!("--size={}", args.size));
    out
}

/// The frame's settings as given on the command line (the scene's and the defaults
/// otherwise).
fn described(frame: &FrameArgs) -> String {
    let mut parts: Vec<String> = given_flags(frame).map(|(k, v)| format!("{k}={v}")).collect();
    parts.extend(frame.set.iter().cloned());
    if parts.is_empty() {
        "the scene's settings".into()
    } else {
        parts.join(" ")
    }
}

/// The frame's flags given on the command line (but `--set`), by name, with their values.
fn given_flags(frame: &FrameArgs) -> impl Iterator<Item = (&'static str, &String)> {
    [
        ("mode", &frame.mode),
        ("samples", &frame.samples),
        ("radius", &frame.radius),
        ("accumulate", &frame.accumulate),
        ("eye", &frame.eye),
        ("target", &frame.target),
        ("fov", &frame.fov),
    ]
    .into_iter()
    .filter_map(|(k, v)| v.as_ref().map(|v| (k, v)))
}

fn print_sweep(rows: &[ssdo::bench::SweepRow]) -> Result<()> {
    let opt = |v: Option<f64>| v.map(|x| format!("{x:9.2}")).unwrap_or_else(|| format!("{:>9}", "-"));
    outln!("{:40} {:>10} {:>12} {:>9} {:>9}", "configuration", "frame ms", "no-stamps ms", "DO ms", "bounce ms");
    for r in rows {
        let label = r.point.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" ");
        outln!(
            "{label:40} {:10.2} {:12.2} {} {}",
            r.frame_ms,
            r.frame_ms_without_pass_timestamps,
            opt(r.ssdo_ms),
            opt(r.bounce_ms)
        );
    }
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| ((r.width as f64 * r.height as f64 * r.samples as f64) / 1e6, r.frame_ms_without_pass_timestamps))
        .collect();
    if let Some(f) = ssdo::bench::fit_line(&points) {
        outln!(
            "frame cost = {:.2} ms + {:.3} ms per million pixel-samples (pixels x N), R^2 = {:.3}",
            f.intercept,
            f.slope,
            f.r2
        );
    }
    let do_points: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| r.ssdo_ms.map(|ms| ((r.width as f64 * r.height as f64 * r.samples as f64) / 1e6, ms)))
        .collect();
    if let Some(f) = ssdo::bench::fit_line(&do_points) {
        outln!("DO pass cost = {:.2} ms + {:.3} ms per million pixel-samples, R^2 = {:.3}", f.intercept, f.slope, f.r2);
    }
    Ok(())
}

/// Frame ms against N, one series per size (or per other swept values).
fn plot_sweep(rows: &[ssdo::bench::SweepRow], path: &Path) -> Result<()> {
    let mut series: Vec<ssdo::bench::Series> = Vec::new();
    for r in rows {
        let label: Vec<String> =
            r.point.iter().filter(|(k, _)| k != "samples").map(|(k, v)| format!("{k}={v}")).collect();
        let label = if label.is_empty() { format!("{}x{}", r.width, r.height) } else { label.join(" ") };
        let point = (r.samples as f64, r.frame_ms_without_pass_timestamps);
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(point),
            None => series.push(ssdo::bench::Series { label, points: vec![point], point_labels: Vec::new() }),
        }
    }
    for s in &mut series {
        s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    ssdo::bench::plot_png(
        path,
        "GPU frame time against sample count",
        "samples N",
        "frame ms",
        &series,
        &[],
        ssdo::bench::PlotKind::Cost,
    )?;
    Ok(())
}
