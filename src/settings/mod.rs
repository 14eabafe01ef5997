//! Renderer settings: the same names in a scene file's `[settings]` table and in `--set`.

mod kinds;
mod known;
mod parse;
mod table;
mod values;

use std::fmt;

pub use self::kinds::{BouncePatch, BounceSource, GtaoQuality, LightSelection, Mode, Named, Output, Samples};
pub use self::known::{listing, reference_markdown};
pub use self::parse::{parse_samples, SettingText};
pub use self::table::{SettingDoc, Settings, KNOWN};
pub use self::values::{kind_of, ValueKind};

/// What changing a setting makes the renderer redo.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Invalidation {
    /// Nothing: the value is a uniform or push constant read when a frame is recorded.
    Nothing,
    /// The frame: its plan, pipelines or images depend on the value (images that still
    /// fit are reused).
    Frame,
}

/// What changing `key` invalidates (a key that is no setting: the frame).
pub fn invalidation_of(key: &str) -> Invalidation {
    KNOWN.iter().find(|d| d.key == key).map_or(Invalidation::Frame, |d| d.invalidation)
}

/// The settings the renderer reads when it records a frame (uniforms and push
/// constants): changing one allocates and builds nothing.
pub fn record_time() -> impl Iterator<Item = &'static str> {
    KNOWN.iter().filter(|d| d.invalidation == Invalidation::Nothing).map(|d| d.key)
}

/// The most sample directions: one layer each in the direction array.
pub const MAX_SAMPLES: u32 = 2048;

impl Settings {
    /// Sets `key` from its textual value. Unknown keys list the known ones.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), String> {
        let key = key.trim();
        self.set_field(key, value).unwrap_or_else(|| {
            let known: Vec<&str> = KNOWN.iter().map(|d| d.key).collect();
            Err(format!("unknown setting \"{key}\"; known settings: {}", known.join(", ")))
        })
    }

    /// Applies `key=value`.
    pub fn apply(&mut self, assignment: &str) -> Result<(), String> {
        let (key, value) =
            assignment.split_once('=').ok_or_else(|| format!("--set expects key=value, got \"{assignment}\""))?;
        self.set(key, value)
    }

    /// What going from these settings to `new` invalidates: the most any changed key does.
    pub fn invalidation(&self, new: &Settings) -> Invalidation {
        let changed = KNOWN.iter().map(|d| d.key).filter(|k| self.get(k) != new.get(k));
        if changed.map(invalidation_of).any(|i| i == Invalidation::Frame) {
            Invalidation::Frame
        } else {
            Invalidation::Nothing
        }
    }

    /// Total number of sample directions N.
    pub fn sample_count(&self) -> u32 {
        self.samples.count()
    }

    /// The textual value of `key`, as `set` accepts it.
    pub fn get(&self, key: &str) -> Option<String> {
        self.field_text(key)
    }
}

impl fmt::Display for Settings {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let parts: Vec<String> =
            KNOWN.iter().filter_map(|d| self.get(d.key).map(|v| format!("{}={v}", d.key))).collect();
        write!(f, "{}", parts.join(" "))
    }
}

#[cfg(test)]
mod tests;
