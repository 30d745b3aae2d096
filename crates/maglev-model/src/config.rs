//! Parsing TOML into validated types, with errors that name the file, the
//! line, the field and the reason.
//!
//! Every configuration type of the program (parameter sets, controller files,
//! scenarios) goes through [`parse`]: serde does the shape, [`Validate`]
//! checks the values, and both report through one [`ConfigError`]. Its line
//! comes from [`find_line`], the one place that finds a field in the text
//! (keys of `[[faults]]` entries included). Parameter sets implement
//! [`ParamFile`]: how to parse one, and the set the project ships.

use serde::de::DeserializeOwned;
use std::fmt;

/// A configuration file that could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ConfigError {
    /// Where the text came from (a path, or a name such as `<builtin>`).
    pub origin: String,
    /// 1-based line of the offending field, when it can be found.
    pub line: Option<usize>,
    /// Dotted path of the field (`magnet.turns`), empty for whole-file errors.
    pub field: String,
    pub reason: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if !self.field.is_empty() {
            write!(f, ": field `{}`", self.field)?;
        }
        write!(f, ": {}", self.reason)
    }
}

/// A field-level problem found by [`Validate`]; [`parse`] adds file and line.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldError {
    pub field: String,
    pub reason: String,
}

impl FieldError {
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// Prefixes the field path, for nested structs: `magnet` + `turns`.
    pub fn within(mut self, parent: &str) -> Self {
        self.field = if self.field.is_empty() {
            parent.to_owned()
        } else {
            format!("{parent}.{}", self.field)
        };
        self
    }
}

/// Checks of values that serde's types cannot express.
pub trait Validate {
    fn validate(&self) -> Result<(), FieldError>;
}

/// The valid range of a numeric field: finite, above `min` (strictly when
/// `open`) and at most `max` (in `unit`, for the message). Every numeric
/// check of the configuration files is one of these, so a field's range is
/// stated once, next to the field, and every refusal reads alike.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    pub min: f64,
    /// `min` itself is outside the range.
    pub open: bool,
    pub max: f64,
    pub unit: &'static str,
}

impl Range {
    /// Any finite number.
    pub const FINITE: Range = Range::closed(f64::NEG_INFINITY, f64::INFINITY, "");
    /// `0 < x`, finite.
    pub const POSITIVE: Range = Range::positive(f64::INFINITY, "");
    /// `0 ≤ x`, finite.
    pub const NON_NEGATIVE: Range = Range::closed(0.0, f64::INFINITY, "");

    /// `0 < x ≤ max`.
    pub const fn positive(max: f64, unit: &'static str) -> Self {
        Self {
            min: 0.0,
            open: true,
            max,
            unit,
        }
    }

    /// `min ≤ x ≤ max`.
    pub const fn closed(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            open: false,
            max,
            unit,
        }
    }

    /// `min < x ≤ max`.
    pub const fn above(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            open: true,
            max,
            unit,
        }
    }

    pub fn contains(&self, value: f64) -> bool {
        value.is_finite()
            && (value > self.min || (!self.open && value == self.min))
            && value <= self.max
    }

    /// `value`, or an error naming `field` and the range.
    pub fn check(&self, field: &str, value: f64) -> Result<f64, FieldError> {
        if self.contains(value) {
            return Ok(value);
        }
        let unit = if self.unit.is_empty() {
            String::new()
        } else {
            format!(" {}", self.unit)
        };
        let lower = match (self.min, self.open) {
            (0.0, true) => "a positive finite number".to_owned(),
            (0.0, false) => "a finite number >= 0".to_owned(),
            (m, _) if m == f64::NEG_INFINITY => "finite".to_owned(),
            (m, true) => format!("a finite number > {m}{unit}"),
            (m, false) => format!("a finite number >= {m}{unit}"),
        };
        let upper = if self.max < f64::INFINITY {
            format!(" and at most {}{unit}", self.max)
        } else {
            String::new()
        };
        Err(FieldError::new(
            field,
            format!("must be {lower}{upper}, got {value}"),
        ))
    }

    /// A count (`components`, `bogies`) in `min..=max`.
    pub fn count(&self, field: &str, value: usize) -> Result<usize, FieldError> {
        let x = value as f64;
        if x >= self.min && x <= self.max {
            Ok(value)
        } else {
            Err(FieldError::new(
                field,
                format!(
                    "must be from {} to {}{}, got {value}",
                    self.min,
                    self.max,
                    if self.unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {}", self.unit)
                    }
                ),
            ))
        }
    }
}

/// `value` must be finite and strictly positive.
pub fn positive(field: &str, value: f64) -> Result<(), FieldError> {
    Range::POSITIVE.check(field, value).map(drop)
}

/// Every value must be finite and positive; the first that is not is the
/// error (the fields in the order a file lists them).
pub fn all_positive(fields: &[(&str, f64)]) -> Result<(), FieldError> {
    fields
        .iter()
        .try_for_each(|&(field, value)| positive(field, value))
}

/// `value` must be finite and not negative.
pub fn non_negative(field: &str, value: f64) -> Result<(), FieldError> {
    Range::NON_NEGATIVE.check(field, value).map(drop)
}

/// `value` must be finite.
pub fn finite(field: &str, value: f64) -> Result<(), FieldError> {
    Range::FINITE.check(field, value).map(drop)
}

/// A kind of parameter file: parsed and validated from TOML, with the set
/// the project ships in `assets/params` as the default when none is given.
///
/// ```
/// use maglev_model::{config::ParamFile, PointParams};
///
/// let shipped = PointParams::shipped();
/// let text = std::fs::read_to_string(concat!(
///     env!("CARGO_MANIFEST_DIR"),
///     "/../../assets/params/nudt-point.toml"
/// ))
/// .unwrap();
/// assert_eq!(PointParams::parse(&text, "nudt-point.toml").unwrap(), shipped);
/// ```
pub trait ParamFile: Sized {
    /// Parses and validates a parameter file; `origin` names it in errors.
    fn parse(text: &str, origin: &str) -> Result<Self, ConfigError>;
    /// The shipped parameter set of this kind.
    fn shipped() -> Self;
}

/// A parameter file shipped in `assets/params` (embedded at build time; the
/// tests parse every one, so this cannot fail on a released build).
pub(crate) fn shipped<T: DeserializeOwned + Validate>(text: &str, path: &str) -> T {
    parse(text, path).unwrap_or_else(|e| panic!("the shipped {path} is invalid: {e}"))
}

/// Parses `text` (from `origin`) into `T` and validates it.
pub fn parse<T: DeserializeOwned + Validate>(text: &str, origin: &str) -> Result<T, ConfigError> {
    let value: T = toml::from_str(text).map_err(|e| from_toml_error(&e, text, origin))?;
    value.validate().map_err(|e| locate(e, text, origin))?;
    Ok(value)
}

/// Turns a field error into a file error, finding the field's line in `text`
/// ([`find_line`]).
pub fn locate(err: FieldError, text: &str, origin: &str) -> ConfigError {
    ConfigError {
        origin: origin.to_owned(),
        line: find_line(text, &err.field),
        field: err.field,
        reason: err.reason,
    }
}

fn from_toml_error(err: &toml::de::Error, text: &str, origin: &str) -> ConfigError {
    let line = err
        .span()
        .map(|span| text[..span.start.min(text.len())].matches('\n').count() + 1);
    let message = err.message().trim().to_owned();
    // serde names unknown and missing fields inside the message; lift the name.
    let field = quoted_field(&message).unwrap_or_default();
    ConfigError {
        origin: origin.to_owned(),
        line,
        field,
        reason: message,
    }
}

fn quoted_field(message: &str) -> Option<String> {
    for marker in ["unknown field `", "missing field `"] {
        if let Some(rest) = message.split(marker).nth(1) {
            return rest.split('`').next().map(str::to_owned);
        }
    }
    None
}

/// The 1-based line of the dotted field path `field` in the TOML `text`,
/// best effort, for an error message: the line assigning the path's last
/// key in the table its prefix names (`magnet.turns`: `turns` under
/// `[magnet]`). An index names an entry of an array of tables: `faults[2]`
/// is the third `[[faults]]` header, and `faults[2].magnet` the line
/// assigning `magnet` in that entry (its header when the entry has no such
/// key). A path naming a whole table (`track`) finds its `[track]` header.
pub fn find_line(text: &str, field: &str) -> Option<usize> {
    match entry_key(field) {
        Some((name, index, key)) => entry_line(text, name, index, key),
        None => table_line(text, field),
    }
}

/// The key assigned on 1-based line `n` of `text` (unquoted), if that line
/// is an assignment: the field of an error serde located by line only.
pub fn key_on_line(text: &str, n: usize) -> Option<&str> {
    match classify(text.lines().nth(n.checked_sub(1)?)?) {
        Line::Assign(key) if !key.is_empty() && !key.starts_with('[') => Some(key),
        _ => None,
    }
}

/// A TOML line as the line finders see it.
enum Line<'a> {
    /// `[[name]]`: a new entry of the array of tables `name`.
    Entry(&'a str),
    /// `[name]`, or any other line that starts with `[`.
    Table(&'a str),
    /// `key = …`, the key trimmed and unquoted.
    Assign(&'a str),
    Other,
}

fn classify(raw: &str) -> Line<'_> {
    let line = raw.trim();
    if let Some(rest) = line.strip_prefix("[[") {
        return Line::Entry(rest.split("]]").next().unwrap_or(rest).trim());
    }
    if let Some(rest) = line.strip_prefix('[') {
        return Line::Table(rest.split(']').next().unwrap_or(rest).trim());
    }
    match line.split_once('=') {
        Some((key, _)) => Line::Assign(key.trim().trim_matches('"')),
        None => Line::Other,
    }
}

/// `faults[2].magnet` -> (`faults`, 2, `magnet`): a key inside an entry of
/// an array of tables.
fn entry_key(field: &str) -> Option<(&str, usize, &str)> {
    let (head, key) = field.split_once("].")?;
    let (name, index) = head.split_once('[')?;
    Some((name, index.parse().ok()?, key))
}

/// Line of `key` in the `index`-th `[[name]]` entry, or of that entry's
/// header; the entry ends at the next table or entry header.
fn entry_line(text: &str, name: &str, index: usize, key: &str) -> Option<usize> {
    let mut seen = 0;
    let mut header = None;
    for (n, raw) in text.lines().enumerate() {
        match classify(raw) {
            Line::Entry(_) | Line::Table(_) if header.is_some() => break,
            Line::Entry(entry) if entry == name => {
                if seen == index {
                    header = Some(n + 1);
                }
                seen += 1;
            }
            Line::Assign(k) if header.is_some() && k == key => return Some(n + 1),
            _ => {}
        }
    }
    header
}

/// Line of a field outside arrays of tables: the last key assigned in the
/// table the path's prefix names, or the header of the `faults[2]` entry
/// the whole path names, or the `[track]` header of a whole table.
fn table_line(text: &str, field: &str) -> Option<usize> {
    let mut parts: Vec<&str> = field.split('.').collect();
    // Array indices such as `faults[2]` become the table name `faults`.
    let index = parts
        .last()
        .and_then(|p| p.split_once('['))
        .map(|(name, idx)| (name.to_owned(), idx.trim_end_matches(']').parse().ok()));
    let key = parts.pop()?;
    let (key, entry) = match &index {
        Some((name, Some(i))) if !name.is_empty() => (name.as_str(), Some(*i)),
        _ => (key.split('[').next().unwrap_or(key), None),
    };
    let table = parts.join(".");
    let mut current = "";
    let mut seen_entries: usize = 0;
    let mut want_entry = None;
    for (n, raw) in text.lines().enumerate() {
        match classify(raw) {
            Line::Entry(name) => {
                current = name;
                if entry.is_some() && current == key {
                    if Some(seen_entries) == entry {
                        want_entry = Some(n + 1);
                    }
                    seen_entries += 1;
                }
            }
            Line::Table(name) => current = name,
            Line::Assign(assigned) if current == table && assigned == key => return Some(n + 1),
            _ => {}
        }
    }
    want_entry.or_else(|| {
        // A nested table named by the whole path, e.g. `[track]`.
        text.lines()
            .position(|l| l.trim() == format!("[{field}]"))
            .map(|n| n + 1)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        turns: f64,
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        #[allow(dead_code)]
        name: String,
        magnet: Inner,
    }

    impl Validate for Outer {
        fn validate(&self) -> Result<(), FieldError> {
            positive("turns", self.magnet.turns).map_err(|e| e.within("magnet"))
        }
    }

    #[test]
    fn validation_error_names_file_line_and_field() {
        let text = "name = \"x\"\n\n[magnet]\nturns = -3\n";
        let err = parse::<Outer>(text, "p.toml").unwrap_err();
        assert_eq!(err.line, Some(4));
        assert_eq!(err.field, "magnet.turns");
        assert_eq!(
            err.to_string(),
            "p.toml:4: field `magnet.turns`: must be a positive finite number, got -3"
        );
    }

    #[test]
    fn ranges_state_their_bounds_and_refuse_nan() {
        let r = Range::positive(10.0, "s");
        assert_eq!(r.check("dt", 2.0), Ok(2.0));
        assert!(r.check("dt", f64::NAN).is_err());
        assert!(r.check("dt", 0.0).is_err());
        assert_eq!(
            r.check("duration", 1e15).unwrap_err().reason,
            "must be a positive finite number and at most 10 s, got 1000000000000000"
        );
        assert_eq!(
            Range::closed(-0.1, 0.1, "m")
                .check("amplitude", 3.0)
                .unwrap_err()
                .reason,
            "must be a finite number >= -0.1 m and at most 0.1 m, got 3"
        );
        assert!(Range::closed(1.0, 4.0, "").count("bogies", 0).is_err());
        assert_eq!(Range::closed(1.0, 4.0, "").count("bogies", 4), Ok(4));
    }

    #[test]
    fn array_entries_are_found_by_index_and_key() {
        let text = "name = \"x\"\n[[faults]]\ntime = 1\nmagnet = 2\n\n[[faults]]\ntime = 3\n[output]\nmagnet = 4\n";
        assert_eq!(find_line(text, "faults[0].magnet"), Some(4));
        assert_eq!(find_line(text, "faults[1].time"), Some(7));
        // An entry without the key: its header; no such entry: nothing.
        assert_eq!(find_line(text, "faults[1].magnet"), Some(6));
        assert_eq!(find_line(text, "faults[2].magnet"), None);
        assert_eq!(find_line(text, "faults[1]"), Some(6));
        assert_eq!(find_line(text, "output.magnet"), Some(9));
        assert_eq!(key_on_line(text, 4), Some("magnet"));
        assert_eq!(key_on_line(text, 2), None);
        assert_eq!(key_on_line(text, 0), None);
    }

    #[test]
    fn unknown_field_is_named_with_its_line() {
        let text = "name = \"x\"\n[magnet]\nturns = 3\nturnz = 4\n";
        let err = parse::<Outer>(text, "p.toml").unwrap_err();
        assert_eq!(err.field, "turnz");
        assert_eq!(err.line, Some(4));
    }
}
