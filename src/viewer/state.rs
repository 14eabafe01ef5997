//! What the viewer's keys change (report §2.3.4) and the console lines that say so
//! (report figures 10 and 11). Pure: no window, no GPU.

use crate::render::outputs::OUTPUTS;
use crate::settings::{Mode, Output, Settings};

/// A key the viewer reacts to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Key {
    /// X: SSDO or PBR rendering; leaves test rendering.
    X,
    /// O: SSAO rendering (equation 1) or back to SSDO.
    O,
    /// G: GTAO rendering or back to SSDO.
    G,
    /// Left / right: enter test rendering, step through the outputs (wrapping).
    Left,
    Right,
    /// 1..=9: lights 0..=2 (1–3), DO (4), bounce (5), shadows (6), DO shadow
    /// correction (7), blur (8), AO rendering or back to SSDO (9).
    Digit(u8),
    /// R: rotate the main model.
    R,
    /// T: temporal accumulation on or off.
    T,
    /// Space: print the state again.
    Space,
    /// [ and ]: fewer or more sample directions.
    FewerSamples,
    MoreSamples,
    /// - and =: smaller or larger radius.
    SmallerRadius,
    LargerRadius,
}

/// Sample counts the [ and ] keys step through (samplingPhi × samplingTheta).
const SAMPLE_STEPS: [(u32, u32); 8] = [(1, 2), (2, 2), (2, 4), (4, 4), (4, 8), (8, 8), (8, 16), (16, 16)];

/// The viewer's state: the settings it renders with and what the keys toggle.
#[derive(Clone, Debug)]
pub struct ViewerState {
    pub settings: Settings,
    /// The index into [`OUTPUTS`] shown in test rendering, if in test rendering.
    pub test_output: Option<usize>,
    pub rotate: bool,
    pub light_count: usize,
    /// Rendering mode to return to from PBR (X), SSAO (O) or AO (9).
    occluding_mode: Mode,
    /// r_max the scene gets with `radius = auto` (where - and = start from).
    pub auto_radius: f32,
    /// Frames of temporal accumulation that T switches back on.
    history: u32,
}

/// Frames the viewer accumulates while the view rests, unless the settings name more.
pub const VIEWER_HISTORY: u32 = 16;

/// Whether `settings` can show output `index` (the frame produces its buffer).
type Producible<'a> = &'a dyn Fn(&Settings) -> bool;

/// Why `settings` cannot be rendered, if they cannot.
type Check<'a> = &'a dyn Fn(&Settings) -> Result<(), String>;

impl ViewerState {
    pub fn new(settings: Settings, light_count: usize, auto_radius: f32) -> Self {
        let occluding_mode = if settings.mode == Mode::Pbr { Mode::Ssdo } else { settings.mode };
        let test_output = Some(settings.output as usize).filter(|i| *i != 0);
        let history = settings.accumulate.max(VIEWER_HISTORY);
        ViewerState { settings, test_output, rotate: false, light_count, occluding_mode, auto_radius, history }
    }

    /// The r_max rendered with.
    pub fn radius(&self) -> f32 {
        self.settings.radius.unwrap_or(self.auto_radius)
    }

    /// Applies `key`. `producible` says whether a candidate configuration can be
    /// rendered (test rendering skips the outputs the current frame does not produce).
    /// Returns whether anything changed.
    pub fn press(&mut self, key: Key, producible: Producible<'_>) -> bool {
        let before = (self.settings.clone(), self.test_output, self.rotate);
        let radius = self.radius();
        let s = &mut self.settings;
        match key {
            Key::X => {
                if self.test_output.take().is_none() {
                    s.mode = if s.mode == Mode::Pbr { self.occluding_mode } else { Mode::Pbr };
                }
            }
            Key::O => {
                s.mode = if s.mode == Mode::Ssao { Mode::Ssdo } else { Mode::Ssao };
                self.occluding_mode = s.mode;
            }
            Key::Left | Key::Right => {
                let n = OUTPUTS.len();
                let step = if key == Key::Right { 1 } else { n - 1 };
                let mut i = self.test_output.unwrap_or(0);
                // The report's outputType ping-pongs round its range: so does this, over
                // the outputs the current frame produces (at most one full turn).
                for _ in 0..n {
                    i = (i + step) % n;
                    let mut candidate = s.clone();
                    candidate.output = Output::ALL[i];
                    if producible(&candidate) {
                        break;
                    }
                }
                self.test_output = if i == 0 { None } else { Some(i) };
            }
            Key::Digit(d @ 1..=3) => s.lights.toggle(d as usize - 1, self.light_count),
            Key::Digit(4) => s.directional_occlusion = !s.directional_occlusion,
            Key::Digit(5) => s.bounce = !s.bounce,
            Key::Digit(6) => s.shadows = !s.shadows,
            Key::Digit(7) => s.shadow_correction = !s.shadow_correction,
            Key::Digit(8) => s.blur = !s.blur,
            Key::Digit(9) => {
                s.mode = if s.mode == Mode::Ao { Mode::Ssdo } else { Mode::Ao };
                self.occluding_mode = s.mode;
            }
            Key::G => {
                s.mode = if s.mode == Mode::Gtao { Mode::Ssdo } else { Mode::Gtao };
                self.occluding_mode = s.mode;
            }
            Key::Digit(_) => {}
            Key::R => self.rotate = !self.rotate,
            Key::T => {
                if s.accumulate > 1 {
                    self.history = s.accumulate;
                    s.accumulate = 1;
                } else {
                    s.accumulate = self.history.max(2);
                }
            }
            Key::Space => {}
            Key::FewerSamples | Key::MoreSamples => {
                let now = (s.samples.phi, s.samples.theta);
                let n = now.0 * now.1;
                let next = if key == Key::MoreSamples {
                    SAMPLE_STEPS.iter().find(|(a, b)| a * b > n)
                } else {
                    SAMPLE_STEPS.iter().rev().find(|(a, b)| a * b < n)
                };
                if let Some((a, b)) = next {
                    (s.samples.phi, s.samples.theta) = (*a, *b);
                }
            }
            // Factor 1.25 per press from the radius shown (the derived one at first);
            // kept within what the settings accept.
            Key::SmallerRadius => s.radius = Some((radius / 1.25).max(1e-5)),
            Key::LargerRadius => s.radius = Some((radius * 1.25).min(1e5)),
        }
        self.settings.output = self.test_output.map(|i| Output::ALL[i]).unwrap_or(Output::Final);
        // A test output that the new settings no longer produce falls back to the frame.
        if self.test_output.is_some() && !producible(&self.settings) {
            self.test_output = None;
            self.settings.output = Output::Final;
        }
        before != (self.settings.clone(), self.test_output, self.rotate)
    }

    /// Sets `key` to `value` as `--set` does (the panel's widgets). `check` says why a
    /// candidate configuration cannot be rendered, if it cannot: a test output the new
    /// settings no longer produce falls back to the frame, as with the keys. Returns
    /// whether anything changed, or why the change was refused (nothing changes then).
    pub fn set(&mut self, key: &str, value: &str, check: Check<'_>) -> Result<bool, String> {
        let mut s = self.settings.clone();
        s.set(key, value).map_err(|e| format!("{key}={value}: {e}"))?;
        if let Err(e) = check(&s) {
            if s.output == Output::Final || key == "output" {
                return Err(format!("{key}={value}: {e}"));
            }
            s.output = Output::Final;
            check(&s).map_err(|e| format!("{key}={value}: {e}"))?;
        }
        let test_output = Some(s.output as usize).filter(|i| *i != 0);
        if key == "mode" && s.mode != Mode::Pbr {
            self.occluding_mode = s.mode;
        }
        if key == "accumulate" && s.accumulate > 1 {
            self.history = s.accumulate;
        }
        let changed = s != self.settings;
        self.settings = s;
        self.test_output = test_output;
        Ok(changed)
    }

    /// The console lines of the current state (report figures 10 and 11).
    pub fn console(&self) -> Vec<String> {
        let s = &self.settings;
        let st = |b: bool| if b { "true" } else { "false" };
        let testing = self.test_output.is_some();
        let mut lines = vec![
            format!("SSDO rendering - enable status: {} [Press key X to switch]", st(!testing && s.mode == Mode::Ssdo)),
            format!("PBR rendering - enable status: {} [Press key X to switch]", st(!testing && s.mode == Mode::Pbr)),
            format!("SSAO rendering - enable status: {} [Press key O to switch]", st(!testing && s.mode == Mode::Ssao)),
            format!("AO rendering - enable status: {} [Press key 9 to switch]", st(!testing && s.mode == Mode::Ao)),
            format!("GTAO rendering - enable status: {} [Press key G to switch]", st(!testing && s.mode == Mode::Gtao)),
            format!("Test rendering - enable status: {} [Press key left/right to switch]", st(testing)),
        ];
        if let Some(i) = self.test_output {
            lines.push(format!("Test rendering current output is: {} ({})", OUTPUTS[i].name, OUTPUTS[i].description));
            lines.push("[Press key X to exit test rendering]".into());
        }
        for l in 0..self.light_count.min(3) {
            lines.push(format!("Light {l} - enable status: {} [Press key {} to switch]", st(s.lights.is_on(l)), l + 1));
        }
        lines.extend([
            format!("DO - enable status: {} [Press key 4 to switch]", st(s.directional_occlusion)),
            format!("Bounce light - enable status: {} [Press key 5 to switch]", st(s.bounce)),
            format!("Shadow Mapping - enable status: {} [Press key 6 to switch]", st(s.shadows)),
            format!("DO for Shadow Correction - enable status: {} [Press key 7 to switch]", st(s.shadow_correction)),
            format!("Blur - enable status: {} [Press key 8 to switch]", st(s.blur)),
            format!("Main model rotate - enable status: {} [Press key R to switch]", st(self.rotate)),
            format!(
                "Temporal accumulation - enable status: {} ({} frames) [Press key T to switch]",
                st(s.accumulate > 1),
                self.history.max(s.accumulate)
            ),
            format!(
                "Samples: {}x{} = {} [Press keys [ and ] to change]",
                s.samples.phi,
                s.samples.theta,
                s.sample_count()
            ),
            match s.radius {
                Some(r) => format!("Radius: {r} [Press keys - and = to change]"),
                None => format!("Radius: {} (from the scene) [Press keys - and = to change]", self.auto_radius),
            },
            "Camera: drag to orbit, wheel to zoom, WASD/QE to fly; Escape quits".into(),
            "[Press key Space to show info again]".into(),
            "-----".into(),
        ]);
        lines.into_iter().map(|l| format!("[ssdo] {l}")).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(_: &Settings) -> bool {
        true
    }

    #[test]
    fn x_switches_between_ssdo_and_pbr_and_leaves_test_rendering() {
        let mut v = ViewerState::new(Settings::default(), 3, 2.0);
        assert!(v.console()[0].contains("SSDO rendering - enable status: true"));
        assert!(v.press(Key::X, &all));
        assert_eq!(v.settings.mode, Mode::Pbr);
        assert!(v.console()[1].contains("PBR rendering - enable status: true"));
        v.press(Key::X, &all);
        assert_eq!(v.settings.mode, Mode::Ssdo);
        v.press(Key::Right, &all);
        assert_eq!(v.settings.output.name(), OUTPUTS[1].name);
        assert!(v.console().iter().any(|l| l.contains("Test rendering current output is: view_depth")));
        v.press(Key::X, &all);
        assert_eq!(v.settings.output.name(), "final");
        assert_eq!(v.settings.mode, Mode::Ssdo, "X leaves test rendering without switching mode");
    }

    #[test]
    fn left_right_wrap_round_and_skip_what_the_frame_lacks() {
        let mut v = ViewerState::new(Settings::default(), 3, 2.0);
        v.press(Key::Left, &all);
        assert_eq!(
            v.settings.output.name(),
            OUTPUTS[OUTPUTS.len() - 1].name,
            "left from the frame wraps to the last output"
        );
        v.press(Key::Right, &all);
        assert_eq!(v.settings.output.name(), "final", "and right wraps back to the frame");
        let no_ssao = |s: &Settings| !s.output.name().starts_with("ssao");
        for _ in 0..OUTPUTS.len() * 2 {
            v.press(Key::Right, &no_ssao);
            assert!(!v.settings.output.name().starts_with("ssao"));
        }
    }

    #[test]
    fn digits_toggle_lights_and_features() {
        let mut v = ViewerState::new(Settings::default(), 3, 2.0);
        v.press(Key::Digit(2), &all);
        assert!(!v.settings.lights.is_on(1) && v.settings.lights.is_on(0));
        assert!(v.console().iter().any(|l| l == "[ssdo] Light 1 - enable status: false [Press key 2 to switch]"));
        for (d, get) in [
            (4u8, (|s: &Settings| s.directional_occlusion) as fn(&Settings) -> bool),
            (5, |s| s.bounce),
            (6, |s| s.shadows),
            (7, |s| s.shadow_correction),
            (8, |s| s.blur),
        ] {
            let before = get(&v.settings);
            v.press(Key::Digit(d), &all);
            assert_ne!(before, get(&v.settings), "key {d}");
        }
        assert!(!v.press(Key::Space, &all), "space changes nothing");
        assert_eq!(v.settings.accumulate, 1);
        v.press(Key::T, &all);
        assert_eq!(v.settings.accumulate, VIEWER_HISTORY, "T switches accumulation on");
        v.press(Key::T, &all);
        assert_eq!(v.settings.accumulate, 1);
    }

    #[test]
    fn samples_and_radius_step() {
        let mut v = ViewerState::new(Settings::default(), 3, 2.0);
        assert_eq!(v.settings.sample_count(), 8);
        v.press(Key::MoreSamples, &all);
        assert_eq!(v.settings.sample_count(), 16);
        v.press(Key::FewerSamples, &all);
        v.press(Key::FewerSamples, &all);
        assert_eq!(v.settings.sample_count(), 4);
        assert_eq!(v.radius(), 2.0, "the derived radius until a key changes it");
        v.press(Key::LargerRadius, &all);
        assert_eq!(v.settings.radius, Some(2.5));
        v.press(Key::SmallerRadius, &all);
        assert!((v.radius() - 2.0).abs() < 1e-6);
        v.press(Key::O, &all);
        assert_eq!(v.settings.mode, Mode::Ssao);
        v.press(Key::X, &all);
        assert_eq!(v.settings.mode, Mode::Pbr);
        v.press(Key::X, &all);
        assert_eq!(v.settings.mode, Mode::Ssao, "X returns to the occluding mode it left");
    }

    /// 9 switches to the AO baseline and G to GTAO, and back, each with its own console
    /// line; X returns to AO from PBR.
    #[test]
    fn nine_switches_to_ao() {
        let mut v = ViewerState::new(Settings::default(), 3, 2.0);
        assert!(v.console().iter().any(|l| l == "[ssdo] AO rendering - enable status: false [Press key 9 to switch]"));
        assert!(v.press(Key::Digit(9), &all));
        assert_eq!(v.settings.mode, Mode::Ao);
        assert!(v.console().iter().any(|l| l == "[ssdo] AO rendering - enable status: true [Press key 9 to switch]"));
        assert!(v.console()[0].contains("SSDO rendering - enable status: false"));
        v.press(Key::X, &all);
        assert_eq!(v.settings.mode, Mode::Pbr);
        v.press(Key::X, &all);
        assert_eq!(v.settings.mode, Mode::Ao, "X returns to AO");
        v.press(Key::Digit(9), &all);
        assert_eq!(v.settings.mode, Mode::Ssdo);
        v.press(Key::G, &all);
        assert_eq!(v.settings.mode, Mode::Gtao);
        assert!(v.console().iter().any(|l| l == "[ssdo] GTAO rendering - enable status: true [Press key G to switch]"));
        v.press(Key::G, &all);
        assert_eq!(v.settings.mode, Mode::Ssdo);
    }
}
