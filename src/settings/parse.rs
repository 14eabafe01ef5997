//! Parsing of setting values, with messages that name the setting, and their text.
//! The table's rows name these parsers (`whole(1, 16)`, `real(0.0, 1.0)`, `named`).

use super::kinds::{BouncePatch, BounceSource, GtaoQuality, LightSelection, Mode, Named, Output, Samples};
use super::MAX_SAMPLES;

pub(super) fn parse_bool(key: &str, value: &str) -> Result<bool, String> {
    match value.trim().to_ascii_lowercase().as_str() {
        "on" | "true" | "1" | "yes" => Ok(true),
        "off" | "false" | "0" | "no" => Ok(false),
        other => Err(format!("{key}: expected on or off, got \"{other}\"")),
    }
}

pub(super) fn parse_f32(key: &str, value: &str, min: f32, max: f32) -> Result<f32, String> {
    let v: f32 = value.trim().parse().map_err(|_| format!("{key}: expected a number, got \"{value}\""))?;
    if !v.is_finite() || v < min || v > max {
        return Err(format!("{key}: {v} is outside {min}..={max}"));
    }
    Ok(v)
}

pub(super) fn parse_u32(key: &str, value: &str, min: u32, max: u32) -> Result<u32, String> {
    let v: u32 = value.trim().parse().map_err(|_| format!("{key}: expected a whole number, got \"{value}\""))?;
    if v < min || v > max {
        return Err(format!("{key}: {v} is outside {min}..={max}"));
    }
    Ok(v)
}

/// `on` or `off` (also `true`/`false`, `yes`/`no`, `1`/`0`).
pub(super) fn switch(key: &str, value: &str) -> Result<bool, String> {
    parse_bool(key, value)
}

/// A whole number in `min..=max`.
pub(super) fn whole(min: u32, max: u32) -> impl Fn(&str, &str) -> Result<u32, String> {
    move |key, value| parse_u32(key, value, min, max)
}

/// A finite number in `min..=max`.
pub(super) fn real(min: f32, max: f32) -> impl Fn(&str, &str) -> Result<f32, String> {
    move |key, value| parse_f32(key, value, min, max)
}

/// `auto` (None), or what `number` accepts.
pub(super) fn auto_or(
    number: impl Fn(&str, &str) -> Result<f32, String>,
) -> impl Fn(&str, &str) -> Result<Option<f32>, String> {
    move |key, value| if value.trim() == "auto" { Ok(None) } else { number(key, value).map(Some) }
}

/// `off` or `0` (0), or what `number` accepts.
pub(super) fn off_or(number: impl Fn(&str, &str) -> Result<f32, String>) -> impl Fn(&str, &str) -> Result<f32, String> {
    move |key, value| match value.trim() {
        "off" | "0" => Ok(0.0),
        v => number(key, v),
    }
}

/// The text of a value whose 0 is `off`.
pub(super) fn off_when_zero(value: &f32) -> String {
    if *value > 0.0 {
        value.to_string()
    } else {
        "off".into()
    }
}

/// Any whole number (a seed).
pub(super) fn seed(key: &str, value: &str) -> Result<u64, String> {
    value.trim().parse().map_err(|_| format!("{key}: expected a whole number, got \"{value}\""))
}

/// One of `T`'s names, in any case.
pub(super) fn named<T: Named>(key: &str, value: &str) -> Result<T, String> {
    let text = value.trim().to_ascii_lowercase();
    T::ALL.iter().copied().find(|v| v.name() == text).ok_or_else(|| {
        let names: Vec<&str> = T::ALL.iter().map(|v| v.name()).collect();
        let (last, rest) = names.split_last().expect("a named setting has names");
        format!("{key}: expected {} or {last}, got \"{text}\"", rest.join(", "))
    })
}

/// An output's name; the message lists them all.
pub(super) fn output(_key: &str, value: &str) -> Result<Output, String> {
    let name = value.trim();
    Output::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = Output::ALL.iter().map(|o| o.name()).collect();
        format!("unknown output \"{name}\"; outputs: {}", names.join(", "))
    })
}

/// Parses `PHIxTHETA`, e.g. `4x4`.
pub fn parse_samples(value: &str) -> Result<(u32, u32), String> {
    let (a, b) = value
        .trim()
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("samples: expected PHIxTHETA such as 4x4, got \"{value}\""))?;
    let phi: u32 = a.trim().parse().map_err(|_| format!("samples: \"{a}\" is not a whole number"))?;
    let theta: u32 = b.trim().parse().map_err(|_| format!("samples: \"{b}\" is not a whole number"))?;
    if phi == 0 || theta == 0 {
        return Err(format!("samples: {phi}x{theta} has no directions; both factors must be at least 1"));
    }
    let n = phi as u64 * theta as u64;
    if n > MAX_SAMPLES as u64 {
        return Err(format!("samples: {phi}x{theta} = {n} directions; at most {MAX_SAMPLES} are supported"));
    }
    Ok((phi, theta))
}

/// A value's text, as its parser accepts it.
pub trait SettingText {
    fn text(&self) -> String;
}

impl SettingText for bool {
    fn text(&self) -> String {
        if *self { "on" } else { "off" }.into()
    }
}

impl SettingText for u32 {
    fn text(&self) -> String {
        self.to_string()
    }
}

impl SettingText for u64 {
    fn text(&self) -> String {
        self.to_string()
    }
}

impl SettingText for f32 {
    fn text(&self) -> String {
        self.to_string()
    }
}

impl SettingText for Option<f32> {
    fn text(&self) -> String {
        self.map_or_else(|| "auto".to_string(), |v| v.to_string())
    }
}

impl SettingText for Samples {
    fn text(&self) -> String {
        format!("{}x{}", self.phi, self.theta)
    }
}

impl SettingText for LightSelection {
    fn text(&self) -> String {
        match self {
            LightSelection::All => "all".into(),
            LightSelection::Only(v) if v.is_empty() => "none".into(),
            LightSelection::Only(v) => v.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(","),
        }
    }
}

macro_rules! named_text {
    ($($t:ty),*) => {
        $(impl SettingText for $t {
            fn text(&self) -> String {
                Named::name(*self).into()
            }
        })*
    };
}

named_text!(Mode, Output, BouncePatch, BounceSource, GtaoQuality);
