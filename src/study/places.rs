//! Where each key of a scenario file is written: the spans that the `toml` parser gives every
//! key and value, so that a message names the key and its line however the key was written —
//! under a `[section]` header, as a dotted key (`vehicle.car_body_mass = 3.4e4`), inside an
//! inline table (`track = { railpad_stiffness = 1e8 }`) or in an array of tables
//! (`[[track.pattern.sleepers]]`).

use std::ops::Range;
use toml::de::{DeTable, DeValue};

/// One key of the file: its dotted path (array elements as `[i]`), the byte ranges of the key
/// and of its value.
#[derive(Debug, Clone)]
struct Entry {
    path: String,
    key: Range<usize>,
    value: Range<usize>,
}

/// The keys of a TOML text and their places in it.
#[derive(Debug, Clone)]
pub(crate) struct KeyPlaces<'a> {
    text: &'a str,
    entries: Vec<Entry>,
}

impl<'a> KeyPlaces<'a> {
    /// The keys of `text`; with a syntax error, those the parser recovered.
    pub(crate) fn of(text: &'a str) -> Self {
        let (table, _errors) = DeTable::parse_recoverable(text);
        let mut entries = Vec::new();
        collect(table.get_ref(), "", &mut entries);
        Self { text, entries }
    }

    /// The 1-based line of byte `offset`.
    pub(crate) fn line_of(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    /// The line where the key `dotted` (e.g. `track.pattern.sleepers.span`; array indices
    /// may be left out, and then its first occurrence counts) is written, if it is.
    pub(crate) fn line_of_key(&self, dotted: &str) -> Option<usize> {
        self.entries
            .iter()
            .find(|e| e.path == dotted || without_indices(&e.path) == dotted)
            .map(|e| self.line_of(e.key.start))
    }

    /// The innermost key whose key or value holds byte `offset` (where a parser or a type
    /// error points), as its dotted path without array indices, and its line.
    pub(crate) fn key_at(&self, offset: usize) -> Option<(String, usize)> {
        self.entries
            .iter()
            .filter(|e| e.key.contains(&offset) || e.value.contains(&offset))
            .max_by_key(|e| e.path.matches(['.', '[']).count())
            .map(|e| (without_indices(&e.path), self.line_of(e.key.start)))
    }
}

/// `a.b[2].c` → `a.b.c`.
fn without_indices(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut depth = 0usize;
    for c in path.chars() {
        match c {
            '[' => depth += 1,
            ']' => depth = depth.saturating_sub(1),
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

fn collect(table: &DeTable<'_>, prefix: &str, out: &mut Vec<Entry>) {
    for (k, v) in table.iter() {
        let path = if prefix.is_empty() {
            k.get_ref().to_string()
        } else {
            format!("{prefix}.{}", k.get_ref())
        };
        out.push(Entry {
            path: path.clone(),
            key: k.span(),
            value: v.span(),
        });
        collect_value(v.get_ref(), &path, out);
    }
}

fn collect_value(v: &DeValue<'_>, path: &str, out: &mut Vec<Entry>) {
    match v {
        DeValue::Table(t) => collect(t, path, out),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                collect_value(e.get_ref(), &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "vehicle.car_body_mass = 3.0\n\
        [track]\n\
        railpad_stiffness = 1e8\n\
        ballast = { stiffness = 2.0, mass = 3 }\n\
        pattern.spans = 10\n\
        [[track.pattern.sleepers]]\n\
        span = 10\n\
        [[track.pattern.sleepers]]\n\
        span = 4\n\
        ballast_stiffness = 4.8e6\n";

    #[test]
    fn every_way_of_writing_a_key_has_its_line() {
        let p = KeyPlaces::of(TEXT);
        for (key, line) in [
            ("vehicle.car_body_mass", 1),
            ("track", 2),
            ("track.railpad_stiffness", 3),
            ("track.ballast.mass", 4),
            ("track.pattern.spans", 5),
            ("track.pattern.sleepers", 6),
            ("track.pattern.sleepers.span", 7),
            ("track.pattern.sleepers[1].span", 9),
            ("track.pattern.sleepers.ballast_stiffness", 10),
        ] {
            assert_eq!(p.line_of_key(key), Some(line), "{key}");
        }
        assert_eq!(p.line_of_key("track.loss_angle"), None);
        assert_eq!(p.line_of_key("vehicle.car_body"), None);
    }

    #[test]
    fn an_offset_names_the_innermost_key() {
        let p = KeyPlaces::of(TEXT);
        let at = |s: &str| TEXT.find(s).unwrap();
        assert_eq!(
            p.key_at(at("mass = 3 }")),
            Some(("track.ballast.mass".into(), 4))
        );
        assert_eq!(p.key_at(at("3 }")), Some(("track.ballast.mass".into(), 4)));
        assert_eq!(
            p.key_at(at("4.8e6")),
            Some(("track.pattern.sleepers.ballast_stiffness".into(), 10))
        );
        assert_eq!(
            p.key_at(at("3.0")),
            Some(("vehicle.car_body_mass".into(), 1))
        );
        // between keys: nothing
        assert_eq!(p.key_at(at("\n[track]")), None);
    }

    #[test]
    fn a_syntax_error_keeps_the_keys_before_it() {
        let text = "[track]\nloss_angle = 0.2\nrailpad_stiffness = \n";
        let p = KeyPlaces::of(text);
        assert_eq!(p.line_of_key("track.loss_angle"), Some(2));
    }
}
