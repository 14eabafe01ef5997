//! The windowed viewer under Xvfb on lavapipe, validation on: keys sent with xdotool,
//! screenshots taken with xwd and compared with headless renders of the same state.

mod common;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use common::*;
use ssdo::{Renderer, RendererOptions, Scene};

/// The viewer tests run one at a time: each starts an X server and a viewer that renders
/// as fast as lavapipe lets it, and two at once on two cores starve each other's
/// presentation (a window was once left showing the frame before a switch).
static ONE_VIEWER_AT_A_TIME: Mutex<()> = Mutex::new(());

/// Fails with what to install when a tool is missing (scripts/test installs them).
fn require(tool: &str) {
    let found = Command::new("sh").arg("-c").arg(format!("command -v {tool}")).output().map(|o| o.status.success());
    assert!(found.unwrap_or(false), "{tool} is missing: run ./scripts/test (it installs xvfb, xdotool and x11-apps)");
}

struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    fn start() -> Xvfb {
        require("Xvfb");
        // Tests of this binary run in parallel: each takes its own display number.
        static NEXT: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        for attempt in 0..20 {
            let mine = NEXT.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
            let n = 60 + (std::process::id() % 200) * 3 + mine + attempt * 500;
            if Path::new(&format!("/tmp/.X11-unix/X{n}")).exists() || Path::new(&format!("/tmp/.X{n}-lock")).exists() {
                continue;
            }
            let mut child = Command::new("Xvfb")
                // No auto-repeat: a key whose release the server handles late under load
                // must not come back as a second press.
                .args([&format!(":{n}"), "-screen", "0", "800x600x24", "-nolisten", "tcp", "-r"])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("start Xvfb");
            let socket = format!("/tmp/.X11-unix/X{n}");
            let start = Instant::now();
            while !Path::new(&socket).exists() && start.elapsed() < Duration::from_secs(10) {
                std::thread::sleep(Duration::from_millis(50));
            }
            // Ours only if our server is still running (another may hold the number).
            std::thread::sleep(Duration::from_millis(200));
            if Path::new(&socket).exists() && child.try_wait().map(|s| s.is_none()).unwrap_or(false) {
                return Xvfb { child, display: format!(":{n}") };
            }
            let _ = child.kill();
            let _ = child.wait();
        }
        panic!("could not start Xvfb");
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The viewer process and everything it printed.
struct Viewer {
    child: Child,
    lines: Arc<(Mutex<Vec<String>>, Condvar)>,
    display: String,
    window: String,
}

impl Viewer {
    fn start(x: &Xvfb, size: &str) -> Viewer {
        Viewer::start_with(x, size, &[])
    }

    /// The viewer with more flags (`--panel`, `--split MODE`).
    fn start_with(x: &Xvfb, size: &str, extra: &[&str]) -> Viewer {
        require("xdotool");
        let mut child = Command::new(env!("CARGO_BIN_EXE_ssdo"))
            .args(["view", "--size", size, "--log-frames", "--accumulate", "1"])
            .args(extra)
            .env("DISPLAY", &x.display)
            .env("SSDO_VALIDATION", "1")
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start ssdo view");
        let lines: Arc<(Mutex<Vec<String>>, Condvar)> = Arc::new((Mutex::new(Vec::new()), Condvar::new()));
        for stream in [
            Box::new(child.stdout.take().unwrap()) as Box<dyn std::io::Read + Send>,
            Box::new(child.stderr.take().unwrap()),
        ] {
            let lines = lines.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(stream).lines().map_while(|l| l.ok()) {
                    let (m, c) = &*lines;
                    m.lock().unwrap().push(line);
                    c.notify_all();
                }
            });
        }
        let mut v = Viewer { child, lines, display: x.display.clone(), window: String::new() };
        v.wait_for(|l| l.contains("frame 2 presented"), "the first frames");
        let out = v.xdotool(&["search", "--sync", "--name", "^ssdo"]);
        v.window = out.lines().next().expect("the viewer's window").trim().to_string();
        v
    }

    fn xdotool(&self, args: &[&str]) -> String {
        let o = Command::new("xdotool").args(args).env("DISPLAY", &self.display).output().expect("xdotool");
        assert!(o.status.success(), "xdotool {args:?}: {}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).to_string()
    }

    /// Number of lines printed so far.
    fn mark(&self) -> usize {
        self.lines.0.lock().unwrap().len()
    }

    /// Waits for a line (printed after `since`) matching `pred`.
    fn wait_for_after(&self, since: usize, pred: impl Fn(&str) -> bool, what: &str) -> String {
        let (m, c) = &*self.lines;
        let deadline = Instant::now() + Duration::from_secs(120);
        let mut lines = m.lock().unwrap();
        loop {
            if let Some(l) = lines.iter().skip(since).find(|l| pred(l)) {
                return l.clone();
            }
            let now = Instant::now();
            assert!(now < deadline, "timed out waiting for {what}; output:\n{}", lines.join("\n"));
            lines = c.wait_timeout(lines, deadline - now).unwrap().0;
        }
    }

    fn wait_for(&self, pred: impl Fn(&str) -> bool, what: &str) -> String {
        self.wait_for_after(0, pred, what)
    }

    /// Waits until two more frames have been presented after line `since`.
    fn settle(&self, since: usize) {
        let count = || self.lines.0.lock().unwrap().iter().skip(since).filter(|l| l.ends_with("presented")).count();
        let deadline = Instant::now() + Duration::from_secs(120);
        while count() < 2 {
            assert!(Instant::now() < deadline, "no frames presented");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Presses `key` and waits for the console line `expect` and two new frames.
    fn press(&self, key: &str, expect: &str) {
        let since = self.mark();
        self.xdotool(&["windowfocus", "--sync", &self.window]);
        self.xdotool(&["key", key]);
        self.wait_for_after(since, |l| l.contains(expect), expect);
        let after = self.mark();
        self.settle(after);
    }

    /// A screenshot once the window shows `expected` (within `assert_matches`'s
    /// tolerance), taken again after each newly presented frame for up to 60 s: the X11
    /// presentation of lavapipe's FIFO swapchain may show a frame some presents after
    /// its "presented" line, most under load (a CI run beside other renders once saw
    /// the SSDO frame two presents after the switch to PBR). Fails as `assert_matches`
    /// does if the window never shows it.
    fn screenshot_showing(&self, expected: &image::RgbaImage, what: &str) -> image::RgbaImage {
        let deadline = Instant::now() + Duration::from_secs(120);
        loop {
            let since = self.mark();
            let shot = self.screenshot();
            if within_tolerance(difference(&shot, expected)) || Instant::now() >= deadline {
                if !within_tolerance(difference(&shot, expected)) {
                    // What the viewer said meanwhile (which state lines, how many frames).
                    let out = self.output();
                    let frames = out.lines().filter(|l| l.ends_with("presented")).count();
                    let said: Vec<&str> = out.lines().filter(|l| !l.ends_with("presented")).collect();
                    let tail = &said[said.len().saturating_sub(40)..];
                    eprintln!("viewer output ({frames} frames presented), its other lines:\n{}", tail.join("\n"));
                }
                assert_matches(&shot, expected, what);
                return shot;
            }
            self.wait_for_after(since, |l| l.ends_with("presented"), "a frame presented");
        }
    }

    fn screenshot(&self) -> image::RgbaImage {
        require("xwd");
        let o = Command::new("xwd")
            .args(["-silent", "-id", &self.window])
            .env("DISPLAY", &self.display)
            .output()
            .expect("xwd");
        assert!(o.status.success());
        parse_xwd(&o.stdout)
    }

    fn output(&self) -> String {
        self.lines.0.lock().unwrap().join("\n")
    }

    /// Presses Escape and checks that the viewer quits cleanly: exit status 0 within a
    /// minute, no validation error anywhere. Returns everything it printed.
    fn quit_cleanly(&mut self) -> String {
        self.xdotool(&["windowfocus", "--sync", &self.window]);
        self.xdotool(&["key", "Escape"]);
        let start = Instant::now();
        let status = loop {
            if let Some(s) = self.child.try_wait().unwrap() {
                break s;
            }
            assert!(start.elapsed() < Duration::from_secs(60), "the viewer did not quit");
            std::thread::sleep(Duration::from_millis(100));
        };
        let out = self.output();
        assert!(status.success(), "the viewer failed:\n{out}");
        assert!(!out.contains("validation:") && !out.contains("Validation Error"), "validation errors:\n{out}");
        out
    }
}

impl Drop for Viewer {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Decodes an X Window Dump of a 24/32-bit TrueColor window.
fn parse_xwd(d: &[u8]) -> image::RgbaImage {
    let field = |i: usize| u32::from_be_bytes([d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]]) as usize;
    let (header, width, height) = (field(0), field(4) as u32, field(5) as u32);
    let (byte_order, bits_per_pixel, bytes_per_line, ncolors) = (field(7), field(11), field(12), field(19));
    let (red_mask, green_mask, blue_mask) = (field(14) as u32, field(15) as u32, field(16) as u32);
    assert_eq!(bits_per_pixel, 32, "a 24-bit TrueColor screen");
    let data = &d[header + ncolors * 12..];
    let mut img = image::RgbaImage::new(width, height);
    let channel = |v: u32, mask: u32| ((v & mask) >> mask.trailing_zeros()) as u8;
    for y in 0..height {
        for x in 0..width {
            let o = y as usize * bytes_per_line + x as usize * 4;
            let b = [data[o], data[o + 1], data[o + 2], data[o + 3]];
            let v = if byte_order == 0 { u32::from_le_bytes(b) } else { u32::from_be_bytes(b) };
            img.put_pixel(
                x,
                y,
                image::Rgba([channel(v, red_mask), channel(v, green_mask), channel(v, blue_mask), 255]),
            );
        }
    }
    img
}

/// Max and mean absolute channel difference.
fn difference(a: &image::RgbaImage, b: &image::RgbaImage) -> (u8, f32) {
    assert_eq!(a.dimensions(), b.dimensions());
    let mut max = 0u8;
    let mut sum = 0u64;
    for (p, q) in a.pixels().zip(b.pixels()) {
        for c in 0..3 {
            let d = p.0[c].abs_diff(q.0[c]);
            max = max.max(d);
            sum += d as u64;
        }
    }
    (max, sum as f32 / (a.width() * a.height() * 3) as f32)
}

/// A rectangle of pixels, `[x0, x1) × [y0, y1)`.
type Region = (u32, u32, u32, u32);

/// Max and mean absolute channel difference over the pixels where `inside` holds.
fn difference_where(a: &image::RgbaImage, b: &image::RgbaImage, inside: impl Fn(u32, u32) -> bool) -> (u8, f32) {
    assert_eq!(a.dimensions(), b.dimensions());
    let (mut max, mut sum, mut count) = (0u8, 0u64, 0u64);
    for ((x, y, p), q) in a.enumerate_pixels().zip(b.pixels()) {
        if !inside(x, y) {
            continue;
        }
        for c in 0..3 {
            let d = p.0[c].abs_diff(q.0[c]);
            max = max.max(d);
            sum += d as u64;
        }
        count += 3;
    }
    assert!(count > 0, "an empty region");
    (max, sum as f32 / count as f32)
}

fn within(r: Region) -> impl Fn(u32, u32) -> bool {
    move |x, y| x >= r.0 && x < r.2 && y >= r.1 && y < r.3
}

/// The numbers in a console line, in order (signs kept).
fn numbers(line: &str) -> Vec<i64> {
    line.split(|c: char| !(c.is_ascii_digit() || c == '-'))
        .filter_map(|t| t.trim_start_matches('-').parse::<i64>().ok().map(|v| if t.starts_with('-') { -v } else { v }))
        .collect()
}

/// Screenshots until every `(region, expected)` matches within `within_tolerance`
/// (for up to two minutes of presented frames); fails naming the first that never did.
fn screenshot_matching(v: &Viewer, parts: &[(&str, Region, &image::RgbaImage)]) -> image::RgbaImage {
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        let since = v.mark();
        let shot = v.screenshot();
        let diffs: Vec<(u8, f32)> = parts.iter().map(|(_, r, e)| difference_where(&shot, e, within(*r))).collect();
        if diffs.iter().all(|d| within_tolerance(*d)) {
            for ((what, _, _), (max, mean)) in parts.iter().zip(&diffs) {
                println!("{what}: window vs headless max {max}, mean {mean:.3}");
            }
            return shot;
        }
        if Instant::now() >= deadline {
            let (i, (max, mean)) = diffs.iter().enumerate().find(|(_, d)| !within_tolerance(**d)).unwrap();
            let dir = std::env::temp_dir();
            let _ = shot.save(dir.join(format!("viewer-{}-actual.png", parts[i].0)));
            let _ = parts[i].2.save(dir.join(format!("viewer-{}-expected.png", parts[i].0)));
            panic!("{}: the window differs from the headless render (max {max}, mean {mean})", parts[i].0);
        }
        v.wait_for_after(since, |l| l.ends_with("presented"), "a frame presented");
    }
}

fn headless(assignments: &[&str], w: u32, h: u32) -> image::RgbaImage {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let mut r = Renderer::new(device.clone(), &scene, &settings(&scene, assignments), w, h, RendererOptions::default())
        .unwrap();
    r.render().unwrap();
    let img = r.read_display().unwrap();
    drop(r);
    assert_clean(&device);
    img
}

/// How far the window may be from the headless render: the swapchain copy and the X
/// server's visual round a channel by at most a step or two.
fn within_tolerance((max, mean): (u8, f32)) -> bool {
    max <= 2 && mean <= 0.25
}

fn assert_matches(window: &image::RgbaImage, expected: &image::RgbaImage, what: &str) {
    let (max, mean) = difference(window, expected);
    println!("{what}: window vs headless max {max}, mean {mean:.3}");
    if !within_tolerance((max, mean)) {
        let dir = std::env::temp_dir();
        let _ = window.save(dir.join(format!("viewer-{what}-actual.png")));
        let _ = expected.save(dir.join(format!("viewer-{what}-expected.png")));
        panic!("{what}: the window differs from the headless render (max {max}, mean {mean}); see {}", dir.display());
    }
}

#[test]
fn the_viewer_shows_what_the_headless_renderer_renders_and_follows_the_keys() {
    let _one = ONE_VIEWER_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    setup();
    let x = Xvfb::start();
    let mut v = Viewer::start(&x, "320x180");
    // The console's opening lines (report figure 10).
    v.wait_for(|l| l == "[ssdo] SSDO rendering - enable status: true [Press key X to switch]", "the state lines");
    v.wait_for(|l| l.contains("Light 2 - enable status: true [Press key 3 to switch]"), "the light lines");

    // The first presented frames match the headless render: no black floor.
    // Taken at once, not polled: whatever the window shows is one of its first frames.
    let first = v.screenshot();
    assert_eq!(first.dimensions(), (320, 180));
    assert_matches(&first, &headless(&[], 320, 180), "first-frame");

    // X: PBR rendering.
    v.press("x", "PBR rendering - enable status: true");
    let pbr = v.screenshot_showing(&headless(&["mode=pbr"], 320, 180), "pbr");
    assert!(difference(&pbr, &first).1 > 0.5, "X changes the image");

    // Right: test rendering, first output after the frame.
    v.press("Right", "Test rendering current output is: view_depth");
    v.screenshot_showing(&headless(&["mode=pbr", "output=view_depth"], 320, 180), "test-view-depth");

    // X leaves test rendering; X again returns to SSDO; 1 switches light 0 off.
    v.press("x", "Test rendering - enable status: false");
    v.press("x", "SSDO rendering - enable status: true");
    v.press("1", "Light 0 - enable status: false [Press key 1 to switch]");
    let dimmer = v.screenshot_showing(&headless(&["lights=1,2"], 320, 180), "light-0-off");
    let lum = |img: &image::RgbaImage| img.pixels().map(|p| p.0[0] as f64 + p.0[1] as f64 + p.0[2] as f64).sum::<f64>();
    assert!(lum(&dimmer) < lum(&first) * 0.97, "switching the key light off darkens the frame");

    // T switches temporal accumulation on and off (off here: the window is compared
    // with single headless frames).
    v.press("t", "Temporal accumulation - enable status: true (16 frames) [Press key T to switch]");
    v.press("t", "Temporal accumulation - enable status: false (16 frames) [Press key T to switch]");

    // Space prints the state again.
    let since = v.mark();
    v.xdotool(&["key", "space"]);
    v.wait_for_after(since, |l| l.contains("[Press key Space to show info again]"), "the state after Space");

    // Resize: the swapchain and every target follow; the image still matches.
    let since = v.mark();
    v.xdotool(&["windowsize", "--sync", &v.window, "400", "240"]);
    v.settle(since);
    let start = Instant::now();
    let mut big = v.screenshot();
    while big.dimensions() != (400, 240) && start.elapsed() < Duration::from_secs(30) {
        std::thread::sleep(Duration::from_millis(200));
        big = v.screenshot();
    }
    let since = v.mark();
    v.settle(since);
    v.screenshot_showing(&headless(&["lights=1,2"], 400, 240), "resized");

    // Minimise and restore: no crash, frames go on afterwards.
    v.xdotool(&["windowminimize", "--sync", &v.window]);
    std::thread::sleep(Duration::from_millis(500));
    v.xdotool(&["windowmap", "--sync", &v.window]);
    let since = v.mark();
    v.settle(since);

    // Escape quits cleanly: exit status 0, no validation error anywhere.
    v.quit_cleanly();
}

/// Resizes that alternate between two sizes, each followed by a frame presented at the new
/// size: every one recreates the swapchain (and the frame's screen-sized images), with
/// validation on. 32 of them: each takes the same path, so more would check nothing new.
const RECREATIONS: usize = 32;

/// The swapchain is recreated RECREATIONS times (resizes), without a crash or a
/// validation error, and the viewer still quits cleanly.
#[test]
fn swapchain_recreations_one_after_another() {
    let _one = ONE_VIEWER_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    setup();
    let x = Xvfb::start();
    let mut v = Viewer::start(&x, "160x90");
    for i in 0..RECREATIONS {
        let (w, h) = if i % 2 == 0 { ("200", "120") } else { ("160", "90") };
        let since = v.mark();
        v.xdotool(&["windowsize", "--sync", &v.window, w, h]);
        // One frame after the resize (and its swapchain recreation) has been presented.
        v.wait_for_after(since, |l| l.ends_with("presented"), "a frame after the resize");
    }
    let since = v.mark();
    v.settle(since);
    let shot = v.screenshot();
    assert!(matches!(shot.dimensions(), (160, 90) | (200, 120)), "{:?}", shot.dimensions());
    let out = v.quit_cleanly();
    assert!(out.matches("presented").count() >= RECREATIONS);
}

/// F1's panel: drawn over the rectangle the viewer reports and nowhere else (the rest of
/// the window is the headless render of the same view); hidden again, the window is the
/// frame alone.
#[test]
fn the_panel_draws_over_its_rectangle_and_nowhere_else() {
    let _one = ONE_VIEWER_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    setup();
    let x = Xvfb::start();
    let (w, h) = (640, 360);
    let mut v = Viewer::start_with(&x, &format!("{w}x{h}"), &["--panel"]);
    let line = v.wait_for(|l| l.contains("panel shown over pixels"), "the panel's rectangle");
    let n = numbers(line.split("pixels").nth(1).unwrap());
    let [x0, x1, y0, y1] = [n[0], n[1], n[2], n[3]].map(|v| v.clamp(0, w.max(h) as i64) as u32);
    assert!(x1 > x0 + 100 && y1 > y0 + 100 && x1 < w - 100, "a panel of some size at the left: {line}");
    let expected = headless(&[], w, h);
    let right_of_panel = (x1, 0, w, h);
    let shot = screenshot_matching(&v, &[("beside-the-panel", right_of_panel, &expected)]);
    let outside = difference_where(&shot, &expected, |px, py| !(px >= x0 && px < x1 && py >= y0 && py < y1));
    assert!(within_tolerance(outside), "the panel drew outside its rectangle: {outside:?}");
    let (_, inside) = difference_where(&shot, &expected, within((x0, y0, x1, y1)));
    assert!(inside > 8.0, "the panel covers its rectangle (mean difference {inside})");
    v.press("F1", "panel hidden");
    v.screenshot_showing(&expected, "panel-hidden");
    v.quit_cleanly();
}

/// F2's split screen: SSDO left of the divider, GTAO right of it, each half the headless
/// render of its mode; F12 writes both halves and the split into the screenshot's files;
/// F2 again leaves SSDO alone.
#[test]
fn the_split_screen_shows_each_mode_on_its_side_of_the_divider() {
    let _one = ONE_VIEWER_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    setup();
    let x = Xvfb::start();
    let dir = std::env::temp_dir().join(format!("ssdo-split-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (w, h) = (480, 270);
    let mut v =
        Viewer::start_with(&x, &format!("{w}x{h}"), &["--split", "gtao", "--screenshot-dir", dir.to_str().unwrap()]);
    let line = v.wait_for(|l| l.contains("split screen: ssdo left of column"), "the split screen");
    assert!(line.contains("gtao from it on"), "{line}");
    let n = numbers(line.split("column").nth(1).unwrap());
    let (column, label_rows) = (n[0] as u32, n[2] as u32);
    assert!(column > w / 4 && column < 3 * w / 4 && label_rows < h / 4, "{line}");
    let ssdo = headless(&[], w, h);
    let gtao = headless(&["mode=gtao"], w, h);
    // Left of the divider's line and right of it, below the labels.
    let left = (0, label_rows, column - 2, h);
    let right = (column + 2, label_rows, w, h);
    let (_, apart) = difference_where(&ssdo, &gtao, within(left));
    assert!(apart > 0.5, "SSDO and GTAO differ there (mean {apart}), or the check would mean nothing");
    screenshot_matching(&v, &[("split-left-ssdo", left, &ssdo), ("split-right-gtao", right, &gtao)]);

    v.press("F12", "[ssdo] screenshot");
    let png = dir.join("ssdo-001.png");
    let written = image::open(&png).expect("the screenshot's PNG").to_rgba8();
    assert_eq!(written.dimensions(), (w, h));
    let d = difference_where(&written, &ssdo, within((0, 0, column, h)));
    assert!(within_tolerance(d), "the PNG's left half is the SSDO frame: {d:?}");
    let d = difference_where(&written, &gtao, within((column, 0, w, h)));
    assert!(within_tolerance(d), "the PNG's right half is the GTAO frame: {d:?}");
    let sidecar = std::fs::read_to_string(dir.join("ssdo-001.toml")).unwrap();
    assert!(sidecar.contains("right_mode = \"gtao\"") && sidecar.contains(&format!("column = {column}")), "{sidecar}");
    assert!(sidecar.contains("mode = \"ssdo\"") && sidecar.contains("--eye "), "{sidecar}");
    for exr in ["ssdo-001.exr", "ssdo-001-right.exr"] {
        let img = image::open(dir.join(exr)).unwrap_or_else(|e| panic!("{exr}: {e}")).to_rgba32f();
        assert_eq!(img.dimensions(), (w, h), "{exr}");
        assert!(img.pixels().all(|p| p.0.iter().all(|c| c.is_finite())), "{exr} holds a NaN or Inf");
    }

    v.press("F2", "split screen off");
    v.screenshot_showing(&ssdo, "split-off");
    v.quit_cleanly();
    let _ = std::fs::remove_dir_all(&dir);
}
