//! What kind of value each setting takes, read from the table's `values` column and
//! checked against `Settings::set`: what a widget for the setting offers (the viewer's
//! panel).

use super::table::{SettingDoc, KNOWN};
use super::Settings;

/// The values a setting takes, as a widget offers them.
#[derive(Clone, Debug, PartialEq)]
pub enum ValueKind {
    /// `on` or `off`.
    Switch,
    /// One of a few names.
    Choice(Vec<&'static str>),
    /// A number in `[min, max]`; `integer` when `set` refuses fractions. `word` is a
    /// name the setting also takes instead of a number (`auto`, `off`).
    Number { min: f64, max: f64, integer: bool, word: Option<&'static str> },
    /// Free text (sample counts, light lists, seeds): typed and applied whole.
    Text,
}

impl ValueKind {
    /// The kind of `doc`'s values.
    pub fn of(doc: &SettingDoc) -> ValueKind {
        let values = doc.values.trim();
        if values == "on, off" {
            return ValueKind::Switch;
        }
        let name = |w: &str| !w.is_empty() && w.bytes().all(|b| b.is_ascii_lowercase() || b == b'_');
        let words: Vec<&'static str> = values.split(", ").collect();
        if words.len() > 1 && words.iter().all(|w| name(w)) {
            return ValueKind::Choice(words);
        }
        // "A to B", "word, or A to B", "degrees, A to B".
        let (word, range) = match values.rsplit_once(", ") {
            Some((head, range)) => (head.strip_suffix(", or").or(Some(head)), range.trim_start_matches("or ")),
            None => (None, values),
        };
        let word = word.map(str::trim).filter(|w| name(w) && *w != "degrees");
        let Some((lo, hi)) = range.split_once(" to ") else { return ValueKind::Text };
        let (Ok(min), Ok(max)) = (lo.trim().parse::<f64>(), hi.trim().parse::<f64>()) else {
            return ValueKind::Text;
        };
        // Integer-valued when the parser refuses a fraction inside the range.
        let inside = min + (max - min) * 0.37;
        let probe = if inside.fract().abs() < 1e-3 { (inside + 0.5).min(max) } else { inside };
        let integer = Settings::default().set(doc.key, &format!("{probe:.3}")).is_err();
        ValueKind::Number { min, max, integer, word }
    }
}

/// The kind of the setting `key`, if it is one.
pub fn kind_of(key: &str) -> Option<ValueKind> {
    KNOWN.iter().find(|d| d.key == key).map(ValueKind::of)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every value a widget can offer is one `set` takes: both switch states, every
    /// choice, a range's ends and its word.
    #[test]
    fn every_widget_value_is_accepted_by_the_settings() {
        for d in KNOWN {
            let mut s = Settings::default();
            let accept = |s: &mut Settings, v: &str| {
                s.set(d.key, v).unwrap_or_else(|e| panic!("{} = {v}: {e}", d.key));
            };
            match ValueKind::of(d) {
                ValueKind::Switch => {
                    accept(&mut s, "on");
                    accept(&mut s, "off");
                }
                ValueKind::Choice(names) => names.iter().for_each(|n| accept(&mut s, n)),
                ValueKind::Number { min, max, integer, word } => {
                    let text = |v: f64| if integer { format!("{}", v.round() as i64) } else { format!("{v}") };
                    accept(&mut s, &text(min));
                    accept(&mut s, &text(max));
                    if let Some(w) = word {
                        accept(&mut s, w);
                    }
                }
                ValueKind::Text => {
                    let default = Settings::default().get(d.key).unwrap();
                    accept(&mut s, &default);
                }
            }
        }
    }

    #[test]
    fn the_kinds_are_what_the_table_says() {
        assert_eq!(kind_of("bounce"), Some(ValueKind::Switch));
        assert_eq!(kind_of("mode"), Some(ValueKind::Choice(vec!["ssdo", "ssao", "ao", "gtao", "pbr"])));
        assert_eq!(
            kind_of("direction_steps"),
            Some(ValueKind::Number { min: 1.0, max: 14.0, integer: true, word: None })
        );
        assert_eq!(
            kind_of("radius"),
            Some(ValueKind::Number { min: 1e-6, max: 1e6, integer: false, word: Some("auto") })
        );
        assert_eq!(
            kind_of("wide_view"),
            Some(ValueKind::Number { min: 1.5, max: 8.0, integer: false, word: Some("off") })
        );
        assert_eq!(
            kind_of("main_rotation"),
            Some(ValueKind::Number { min: -1e6, max: 1e6, integer: false, word: None })
        );
        assert_eq!(kind_of("samples"), Some(ValueKind::Text));
        assert_eq!(kind_of("lights"), Some(ValueKind::Text));
        assert_eq!(kind_of("no_such_key"), None);
    }
}
