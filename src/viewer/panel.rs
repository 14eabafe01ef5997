//! The on-screen panel: every setting as a widget bound to the settings table (the keys
//! and values `--set` takes), the shown output, the GPU time of every pass, the
//! accumulation's progress, the camera, and the split screen's choices. Pure egui: it
//! reads what the viewer knows and returns what the user asked for.

use std::collections::{HashMap, VecDeque};

use egui::{Color32, Pos2, Rect, RichText, Stroke, Vec2};

use crate::render::outputs::OUTPUTS;
use crate::render::FrameTimings;
use crate::scene::Camera;
use crate::settings::{invalidation_of, Invalidation, Mode, ValueKind, KNOWN};

use super::state::ViewerState;

/// The settings shown first (what a user reaches for), in this order; the rest are
/// under "All settings".
const PRIMARY: &[&str] = &[
    "mode",
    "samples",
    "radius",
    "direction_steps",
    "bounce",
    "shadows",
    "blur",
    "accumulate",
    "half_resolution",
    "far_field",
    "sky_visibility",
    "exposure",
];

/// Frames the frame-time graph spans.
const GRAPH_FRAMES: usize = 240;

/// Weight of a new frame in the smoothed pass times (about a third of a second of frames
/// at 30 frames per second).
const SMOOTHING: f64 = 0.1;

/// What the user asked for through the panel.
#[derive(Clone, Debug, PartialEq)]
pub enum PanelAction {
    /// `key=value`, as `--set` takes it.
    Set(String, String),
    /// Print the flags that reproduce the view.
    PrintCamera,
    /// The split screen on (with the right half's mode) or off.
    Split(Option<Mode>),
    /// The split screen's divider, as a fraction of the width.
    Divider(f32),
    /// Write a screenshot.
    Screenshot,
}

/// GPU times smoothed over frames, and the frame times of the last frames.
#[derive(Default)]
pub struct PassTimes {
    /// Per pass, in frame order: (name, smoothed ms).
    pub passes: Vec<(String, f64)>,
    pub frames: VecDeque<f64>,
}

impl PassTimes {
    /// Adds a frame's timings (a changed list of passes starts the smoothing again).
    pub fn add(&mut self, t: &FrameTimings) {
        let same = self.passes.len() == t.passes.len() && self.passes.iter().zip(&t.passes).all(|(a, b)| a.0 == b.0);
        if same {
            for (p, (_, ms)) in self.passes.iter_mut().zip(&t.passes) {
                p.1 += SMOOTHING * (ms - p.1);
            }
        } else {
            self.passes = t.passes.clone();
        }
        self.frames.push_back(t.frame_ms);
        while self.frames.len() > GRAPH_FRAMES {
            self.frames.pop_front();
        }
    }

    /// The smoothed frame time: the mean of the graph's last 30 frames.
    pub fn frame_ms(&self) -> f64 {
        let n = self.frames.len().min(30);
        if n == 0 {
            return 0.0;
        }
        self.frames.iter().rev().take(n).sum::<f64>() / n as f64
    }
}

/// What the panel shows of the viewer this frame.
pub struct PanelView<'a> {
    pub state: &'a ViewerState,
    /// Per entry of [`OUTPUTS`]: whether the current settings produce it.
    pub producible: &'a [bool],
    pub times: &'a PassTimes,
    pub camera: Camera,
    /// Frames rendered since the view and the settings last changed.
    pub rest_frames: u64,
    /// The split screen's right-hand mode and divider, when it is on.
    pub split: Option<(Mode, f32)>,
    /// The last refusal of a change (shown until the next change).
    pub error: Option<&'a str>,
}

/// The panel's own state across frames: the text being typed into text fields.
#[derive(Default)]
pub struct Panel {
    typing: HashMap<&'static str, String>,
}

/// Modes in the order the panel lists them.
const MODES: [Mode; 5] = [Mode::Ssdo, Mode::Ao, Mode::Gtao, Mode::Ssao, Mode::Pbr];

impl Panel {
    /// Lays out the panel for this frame; returns what the user did and the rectangle
    /// it covers, in points.
    pub fn show(&mut self, ctx: &egui::Context, view: &PanelView<'_>) -> (Vec<PanelAction>, Option<Rect>) {
        let mut actions = Vec::new();
        let height = ctx.content_rect().height();
        // The window's height, whatever its contents: they scroll.
        let shown = egui::Window::new("ssdo")
            .default_pos([8.0, 8.0])
            .fixed_size([300.0, (height - 56.0).max(96.0)])
            .collapsible(false)
            .show(ctx, |ui| {
                egui::ScrollArea::vertical().auto_shrink(false).show(ui, |ui| {
                    self.contents(ui, view, &mut actions);
                });
            });
        (actions, shown.map(|s| s.response.rect))
    }

    fn contents(&mut self, ui: &mut egui::Ui, view: &PanelView<'_>, actions: &mut Vec<PanelAction>) {
        let settings = &view.state.settings;
        ui.label(RichText::new(format!("{:.1} ms per frame (GPU)", view.times.frame_ms())).strong());
        frame_graph(ui, &view.times.frames);
        if settings.accumulate > 1 {
            let done = (view.rest_frames as f32 / settings.accumulate as f32).min(1.0);
            let text = format!(
                "accumulation {} / {} frames",
                view.rest_frames.min(settings.accumulate as u64),
                settings.accumulate
            );
            ui.add(egui::ProgressBar::new(done).text(text));
        }
        egui::CollapsingHeader::new("GPU time per pass").default_open(true).show(ui, |ui| pass_bars(ui, view.times));
        ui.separator();
        if let Some(e) = view.error {
            ui.colored_label(Color32::from_rgb(255, 120, 100), e);
        }
        egui::Grid::new("primary settings").num_columns(2).show(ui, |ui| {
            for key in PRIMARY {
                self.setting_row(ui, key, view, actions);
            }
        });
        output_choice(ui, view, actions);
        egui::CollapsingHeader::new("All settings").default_open(false).show(ui, |ui| {
            egui::Grid::new("all settings").num_columns(2).show(ui, |ui| {
                for d in KNOWN.iter().filter(|d| !PRIMARY.contains(&d.key) && d.key != "output") {
                    self.setting_row(ui, d.key, view, actions);
                }
            });
        });
        ui.separator();
        camera_section(ui, &view.camera, actions);
        ui.separator();
        split_section(ui, view, actions);
        if ui.button("Screenshot (F12)").clicked() {
            actions.push(PanelAction::Screenshot);
        }
    }

    /// One setting: its name (with its meaning on hover) and a widget of its kind.
    fn setting_row(
        &mut self,
        ui: &mut egui::Ui,
        key: &'static str,
        view: &PanelView<'_>,
        actions: &mut Vec<PanelAction>,
    ) {
        let Some(doc) = KNOWN.iter().find(|d| d.key == key) else { return };
        let current = view.state.settings.get(key).unwrap_or_default();
        // A setting that rebuilds the frame is marked: it costs more than a uniform.
        let name = match invalidation_of(key) {
            Invalidation::Nothing => RichText::new(key),
            Invalidation::Frame => RichText::new(format!("{key} *")),
        };
        ui.label(name).on_hover_text(format!("{}\n\nvalues: {}", doc.meaning, doc.values));
        let mut set = |value: String| {
            if value != current {
                actions.push(PanelAction::Set(key.to_string(), value));
            }
        };
        match ValueKind::of(doc) {
            ValueKind::Switch => {
                let mut on = current == "on";
                if ui.checkbox(&mut on, "").changed() {
                    set(if on { "on" } else { "off" }.to_string());
                }
            }
            ValueKind::Choice(names) => {
                egui::ComboBox::from_id_salt(key).selected_text(current.clone()).show_ui(ui, |ui| {
                    for n in names {
                        if ui.selectable_label(current == n, n).clicked() {
                            set(n.to_string());
                        }
                    }
                });
            }
            ValueKind::Number { min, max, integer, word } => {
                ui.horizontal(|ui| {
                    let worded = word.is_some_and(|w| w == current);
                    if let Some(w) = word {
                        let mut on = worded;
                        if ui.checkbox(&mut on, w).changed() {
                            // Leaving the word starts from what it stood for (the
                            // derived radius) or from the range's low end.
                            let start = if key == "radius" { view.state.radius() as f64 } else { min };
                            set(if on { w.to_string() } else { number_text(start.clamp(min, max), integer) });
                        }
                    }
                    if !worded {
                        let mut v: f64 = current.parse().unwrap_or(min);
                        let speed = if integer { 0.05 } else { (v.abs() * 0.01).max(1e-4) };
                        let drag = egui::DragValue::new(&mut v).range(min..=max).speed(speed);
                        let drag = if integer { drag.max_decimals(0) } else { drag.max_decimals(4) };
                        if ui.add(drag).changed() {
                            set(number_text(v, integer));
                        }
                    }
                });
            }
            ValueKind::Text => {
                let typed = self.typing.entry(key).or_insert_with(|| current.clone());
                let response = ui.add(egui::TextEdit::singleline(typed).desired_width(110.0));
                if response.lost_focus() {
                    let value = typed.trim().to_string();
                    *typed = current.clone();
                    set(value);
                } else if !response.has_focus() {
                    *typed = current.clone();
                }
            }
        }
        ui.end_row();
    }
}

/// A number as `set` takes it.
fn number_text(v: f64, integer: bool) -> String {
    if integer {
        format!("{}", v.round() as i64)
    } else {
        // f32 is what the settings hold: its shortest text round-trips.
        format!("{}", v as f32)
    }
}

/// The frame times of the last frames as a line, the slowest at the top.
fn frame_graph(ui: &mut egui::Ui, frames: &VecDeque<f64>) {
    let (rect, _) = ui.allocate_exact_size(Vec2::new(ui.available_width().min(280.0), 40.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, Color32::from_gray(24));
    // The scale: the slowest frame, but at most three times the median, so that a
    // frame that compiled shaders does not flatten the rest (it is drawn at the top).
    let mut sorted: Vec<f64> = frames.iter().copied().collect();
    sorted.sort_by(f64::total_cmp);
    let median = sorted.get(sorted.len() / 2).copied().unwrap_or(1.0);
    let top = sorted.last().copied().unwrap_or(1.0).min(3.0 * median).max(1e-3);
    let points: Vec<Pos2> = frames
        .iter()
        .enumerate()
        .map(|(i, ms)| {
            let x = rect.left() + rect.width() * i as f32 / (GRAPH_FRAMES - 1) as f32;
            let y = rect.bottom() - rect.height() * (ms / top).min(1.0) as f32;
            Pos2::new(x, y)
        })
        .collect();
    if points.len() > 1 {
        painter.add(egui::Shape::line(points, Stroke::new(1.0, Color32::from_rgb(120, 200, 255))));
    }
    painter.text(
        rect.right_top() + Vec2::new(-4.0, 2.0),
        egui::Align2::RIGHT_TOP,
        format!("{top:.1} ms"),
        egui::FontId::monospace(10.0),
        Color32::GRAY,
    );
}

/// Each pass's smoothed GPU time as a bar, in frame order.
fn pass_bars(ui: &mut egui::Ui, times: &PassTimes) {
    if times.passes.is_empty() {
        ui.label("(no timings yet)");
        return;
    }
    let top = times.passes.iter().map(|p| p.1).fold(1e-3, f64::max);
    let width = ui.available_width().min(280.0);
    for (name, ms) in &times.passes {
        let (rect, _) = ui.allocate_exact_size(Vec2::new(width, 14.0), egui::Sense::hover());
        let painter = ui.painter_at(rect);
        let bar = Rect::from_min_size(
            rect.left_top() + Vec2::new(110.0, 2.0),
            Vec2::new(((rect.width() - 170.0) * (ms / top) as f32).max(1.0), 10.0),
        );
        painter.rect_filled(bar, 1.0, Color32::from_rgb(90, 160, 90));
        let font = egui::FontId::monospace(10.0);
        painter.text(rect.left_center(), egui::Align2::LEFT_CENTER, name, font.clone(), Color32::LIGHT_GRAY);
        painter.text(rect.right_center(), egui::Align2::RIGHT_CENTER, format!("{ms:.2} ms"), font, Color32::LIGHT_GRAY);
    }
}

/// The shown buffer, from the outputs the frame produces, with its description.
fn output_choice(ui: &mut egui::Ui, view: &PanelView<'_>, actions: &mut Vec<PanelAction>) {
    let current = view.state.settings.output.name();
    ui.horizontal(|ui| {
        ui.label("output");
        egui::ComboBox::from_id_salt("output").selected_text(current).width(180.0).show_ui(ui, |ui| {
            for (o, _) in OUTPUTS.iter().zip(view.producible).filter(|(_, ok)| **ok) {
                if ui.selectable_label(current == o.name, o.name).on_hover_text(o.description).clicked()
                    && current != o.name
                {
                    actions.push(PanelAction::Set("output".into(), o.name.into()));
                }
            }
        });
    });
    ui.small(crate::render::outputs::info(view.state.settings.output).description);
}

/// The camera's eye, target and field of view, and the flags that reproduce it.
fn camera_section(ui: &mut egui::Ui, camera: &Camera, actions: &mut Vec<PanelAction>) {
    let v = |p: glam::Vec3| format!("{:.3}, {:.3}, {:.3}", p.x, p.y, p.z);
    ui.monospace(format!("eye    {}", v(camera.eye)));
    ui.monospace(format!("target {}", v(camera.target)));
    ui.monospace(format!("fov    {:.2}°", camera.fov_y_deg));
    if ui.button("Print --eye/--target/--fov").clicked() {
        actions.push(PanelAction::PrintCamera);
    }
}

/// The split screen: on or off, the right half's mode, the divider.
fn split_section(ui: &mut egui::Ui, view: &PanelView<'_>, actions: &mut Vec<PanelAction>) {
    let mut on = view.split.is_some();
    if ui.checkbox(&mut on, "Split screen (F2)").changed() {
        actions.push(PanelAction::Split(on.then(|| default_comparison(view.state.settings.mode))));
    }
    let Some((right, divider)) = view.split else { return };
    ui.horizontal(|ui| {
        ui.label("right half");
        egui::ComboBox::from_id_salt("split mode").selected_text(right.name()).show_ui(ui, |ui| {
            for m in MODES {
                if ui.selectable_label(m == right, m.name()).clicked() && m != right {
                    actions.push(PanelAction::Split(Some(m)));
                }
            }
        });
    });
    let mut d = divider;
    if ui.add(egui::Slider::new(&mut d, 0.0..=1.0).text("divider")).changed() {
        actions.push(PanelAction::Divider(d));
    }
}

/// What the split screen compares a mode with first: SSDO with GTAO (what engines
/// ship), every other mode with SSDO.
pub fn default_comparison(left: Mode) -> Mode {
    if left == Mode::Ssdo {
        Mode::Gtao
    } else {
        Mode::Ssdo
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::Settings;

    /// Laid out with no input over every mode's settings, the panel stays inside the
    /// window and asks for nothing.
    #[test]
    fn the_panel_fits_the_window_and_asks_for_nothing_unprompted() {
        let ctx = egui::Context::default();
        let screen = Rect::from_min_size(Pos2::ZERO, Vec2::new(640.0, 360.0));
        let mut times = PassTimes::default();
        times.add(&FrameTimings { passes: vec![("gbuffer".into(), 2.0), ("ssdo".into(), 9.0)], frame_ms: 14.0 });
        let producible = vec![true; OUTPUTS.len()];
        let mut panel = Panel::default();
        for mode in MODES {
            let settings = Settings { mode, ..Settings::default() };
            let state = ViewerState::new(settings, 3, 2.5);
            let view = PanelView {
                state: &state,
                producible: &producible,
                times: &times,
                camera: crate::scene::Scene::builtin().unwrap().camera,
                rest_frames: 3,
                split: Some((Mode::Gtao, 0.5)),
                error: None,
            };
            // egui sizes a new window over its first passes.
            for _ in 0..3 {
                ctx.begin_pass(egui::RawInput { screen_rect: Some(screen), ..Default::default() });
                let (actions, rect) = panel.show(&ctx, &view);
                ctx.end_pass().textures_delta.clear();
                assert_eq!(actions, vec![], "{mode:?}");
                let rect = rect.expect("the panel is shown");
                assert!(screen.contains_rect(rect.shrink(1.0)), "{mode:?}: {rect:?} leaves the window");
            }
        }
    }

    #[test]
    fn smoothed_times_follow_the_frames_and_restart_with_new_passes() {
        let mut t = PassTimes::default();
        let frame = |ms: f64| FrameTimings { passes: vec![("ssdo".into(), ms)], frame_ms: ms };
        t.add(&frame(10.0));
        for _ in 0..100 {
            t.add(&frame(20.0));
        }
        assert!((t.passes[0].1 - 20.0).abs() < 0.01, "{:?}", t.passes);
        assert_eq!(t.frame_ms(), 20.0);
        t.add(&FrameTimings { passes: vec![("gtao".into(), 5.0)], frame_ms: 5.0 });
        assert_eq!(t.passes, vec![("gtao".to_string(), 5.0)]);
        assert!(t.frames.len() <= GRAPH_FRAMES);
    }
}
