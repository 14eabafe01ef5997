//! Unit tests of the settings (`src/settings/mod.rs`, the table in `table.rs`).

use super::*;

#[test]
fn every_known_key_round_trips() {
    let defaults = Settings::default();
    for SettingDoc { key, .. } in KNOWN {
        let value = defaults.get(key).expect("every known key has a value");
        let mut s = Settings::default();
        s.set(key, &value).unwrap_or_else(|e| panic!("{key}={value}: {e}"));
        assert_eq!(s, defaults, "{key}");
    }
}

#[test]
fn uniform_settings_invalidate_nothing_and_the_rest_the_frame() {
    let a = Settings::default();
    for (key, value) in [("radius", "2"), ("exposure", "3"), ("blur_radius", "2"), ("main_rotation", "40")] {
        let mut b = a.clone();
        b.set(key, value).unwrap();
        assert_eq!(a.invalidation(&b), Invalidation::Nothing, "{key}");
    }
    for (key, value) in [("samples", "2x2"), ("mode", "ssao"), ("blur", "off"), ("direction_steps", "2")] {
        let mut b = a.clone();
        b.set(key, value).unwrap();
        assert_eq!(a.invalidation(&b), Invalidation::Frame, "{key}");
    }
    assert!(record_time().any(|k| k == "exposure") && !record_time().any(|k| k == "mode"));
}

#[test]
fn unknown_key_lists_the_known_ones() {
    let err = Settings::default().set("radiuss", "1").unwrap_err();
    assert!(err.contains("unknown setting \"radiuss\""), "{err}");
    assert!(err.contains("radius") && err.contains("shadow_correction"), "{err}");
}

#[test]
fn samples_parse_and_reject() {
    assert_eq!(parse_samples("8x4"), Ok((8, 4)));
    assert!(parse_samples("0x0").unwrap_err().contains("at least 1"));
    assert!(parse_samples("4").is_err());
    assert!(parse_samples("64x64").unwrap_err().contains("at most"));
}

/// The occluder record keeps 1 + k per direction in a nibble whose 15 marks a
/// direction the sky cameras closed: 14 points fit, 15 would read as hidden.
#[test]
fn points_per_direction_fit_the_occluder_record() {
    let mut s = Settings::default();
    s.set("direction_steps", "14").unwrap();
    assert_eq!(s.direction_steps, 14);
    let e = s.set("direction_steps", "15").unwrap_err();
    assert!(e.contains("direction_steps") && e.contains("14"), "{e}");
}

#[test]
fn lights_beyond_the_scene_are_refused() {
    let mut s = Settings::default();
    s.apply("lights=0,9").unwrap();
    let e = s.lights.check(3).unwrap_err();
    assert!(e.contains("light 9 does not exist") && e.contains("0 to 2"), "{e}");
    assert!(s.lights.check(10).is_ok() && LightSelection::All.check(0).is_ok());
    assert!(s.lights.check(0).unwrap_err().contains("no lights"));
}

#[test]
fn booleans_and_lights() {
    let mut s = Settings::default();
    s.apply("blur=off").unwrap();
    assert!(!s.blur);
    assert!(s.apply("blur=maybe").is_err());
    s.apply("lights=2,0").unwrap();
    assert_eq!(s.lights, LightSelection::Only(vec![0, 2]));
    assert!(s.lights.is_on(2) && !s.lights.is_on(1));
    s.lights.toggle(1, 3);
    assert_eq!(s.lights, LightSelection::All);
    s.lights.toggle(0, 3);
    assert_eq!(s.lights, LightSelection::Only(vec![1, 2]));
    assert!(s.apply("radius=nan").is_err());
    assert!(s.apply("radius=-1").is_err());
}

/// The top-level fields of a `Debug` rendering of a struct, by name.
fn fields(debug: &str) -> std::collections::BTreeMap<String, String> {
    let inner = debug.split_once('{').map(|(_, r)| r).unwrap_or("").trim_end().trim_end_matches('}');
    let mut out = std::collections::BTreeMap::new();
    let (mut depth, mut start) = (0i32, 0usize);
    let mut parts = Vec::new();
    for (i, c) in inner.char_indices() {
        match c {
            '(' | '[' | '{' => depth += 1,
            ')' | ']' | '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    for p in parts {
        if let Some((name, value)) = p.split_once(':') {
            out.insert(name.trim().to_string(), value.trim().to_string());
        }
    }
    out
}

/// A value of `key` other than its default, as `set` takes it.
fn another_value(key: &str) -> String {
    let current = Settings::default().get(key).unwrap();
    match ValueKind::of(KNOWN.iter().find(|d| d.key == key).unwrap()) {
        ValueKind::Switch => if current == "on" { "off" } else { "on" }.into(),
        ValueKind::Choice(names) => names.iter().find(|n| **n != current).unwrap().to_string(),
        ValueKind::Number { min, max, integer, word } => {
            let v: f64 = if word == Some(current.as_str()) { min.max(1.5) } else { current.parse().unwrap() };
            let stepped = if word == Some(current.as_str()) {
                v
            } else if v + 1.0 <= max {
                v + 1.0
            } else {
                (min + v) / 2.0
            };
            if integer {
                format!("{}", stepped.round() as i64)
            } else {
                format!("{stepped}")
            }
        }
        ValueKind::Text => match key {
            "samples" => "3x5".into(),
            "lights" => "0".into(),
            "seed" => "7".into(),
            "output" => "view_depth".into(),
            other => panic!("{other}: a text setting this test has no other value for"),
        },
    }
}

/// Every field of `Settings` is reached by a key of the table: over all keys, changing
/// one changes some field, and every field is changed by some key. So a new field
/// without a table row fails here, and `invalidation` (which compares the table's keys)
/// sees a change of every field.
#[test]
fn every_field_is_in_the_table() {
    let defaults = fields(&format!("{:?}", Settings::default()));
    assert!(defaults.len() > 40, "the Debug rendering parses into fields: {defaults:?}");
    let mut reached = std::collections::BTreeSet::new();
    for d in KNOWN {
        let value = another_value(d.key);
        let mut s = Settings::default();
        s.set(d.key, &value).unwrap_or_else(|e| panic!("{}={value}: {e}", d.key));
        let changed: Vec<String> =
            fields(&format!("{s:?}")).into_iter().filter(|(k, v)| defaults.get(k) != Some(v)).map(|(k, _)| k).collect();
        assert!(!changed.is_empty(), "{}={value} changes no field", d.key);
        // What `invalidation` compares sees the change.
        assert_ne!(s.get(d.key), Settings::default().get(d.key), "{}={value}", d.key);
        reached.extend(changed);
    }
    let missing: Vec<&String> = defaults.keys().filter(|k| !reached.contains(*k)).collect();
    assert!(missing.is_empty(), "fields no key of the table sets: {missing:?}");
}
