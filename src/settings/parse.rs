//! Parsing of setting values, with messages that name the setting.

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
