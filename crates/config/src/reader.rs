//! The TOML reader with `file:line:col` diagnostics that every config of the
//! workspace is read with: hardware configs (this crate), the `[emvs]` table
//! (`slamhdl-emvs`) and event-camera scenes (`slamhdl-events`).
//!
//! A [`TomlReader`] parses a file once, then reads tables ([`Tab`]) and typed
//! fields from it. Every read that fails records a [`Diagnostic`] (with the
//! file, `line:col`, the dotted field and, for numbers, the allowed range)
//! and returns `None`, so that all problems of a file are reported at once;
//! [`TomlReader::into_error`] sorts them into file order.
//!
//! ```
//! use std::path::Path;
//! use slamhdl_config::reader::{FloatRange, TomlReader};
//!
//! let text = "[camera]\nwidth = 5000\nfx = \"far\"\nfocus = 1\n";
//! let mut r = TomlReader::new(Path::new("scene.toml"), text);
//! let doc = r.parse().unwrap();
//! let camera = r.table(doc.as_table(), "camera", Some("")).unwrap();
//! r.reject_unknown_fields(&camera, &["width", "fx"]);
//! assert_eq!(r.int(Some(&camera), "width", 1..=4096, Some(240)), None);
//! assert_eq!(r.float(Some(&camera), "fx", FloatRange::above(0.0, 1e5), None), None);
//! assert_eq!(
//!     r.into_error().to_string(),
//!     "scene.toml:2:9: field `camera.width` = 5000 is out of range (allowed 1..=4096)\n\
//!      scene.toml:3:6: field `camera.fx` must be a number in > 0.0 and <= 100000.0, found string \"far\"\n\
//!      scene.toml:4:1: unknown field `camera.focus`; expected one of: width, fx"
//! );
//! ```

use std::ops::{Range, RangeInclusive};
use std::path::Path;

pub use toml_edit::{ImDocument, Item, TableLike, Value};

use crate::error::{ConfigError, Diagnostic, DiagnosticKind};
use crate::source::LineIndex;

/// How numbers are written in messages.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum NumberStyle {
    /// Always as a float, Rust's `{:?}`: `100.0`, `0.01`, `1e300`, `NaN`.
    #[default]
    Float,
    /// Integral values without a fraction: `100`, `-3`, `0.01`.
    Plain,
}

impl NumberStyle {
    /// `v` in this style.
    pub fn fmt(self, v: f64) -> String {
        match self {
            NumberStyle::Float => format!("{v:?}"),
            NumberStyle::Plain if v == v.trunc() && v.abs() < 1e15 => format!("{}", v as i64),
            NumberStyle::Plain => format!("{v}"),
        }
    }
}

/// The allowed values of a number field: `lo..=hi`, or `lo < v <= hi`.
/// NaN is never inside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloatRange {
    /// The lower bound.
    pub lo: f64,
    /// The upper bound (always included).
    pub hi: f64,
    /// Whether `lo` itself is excluded.
    pub lo_open: bool,
}

impl FloatRange {
    /// `lo..=hi`.
    pub const fn closed(lo: f64, hi: f64) -> FloatRange {
        FloatRange { lo, hi, lo_open: false }
    }

    /// `lo < v <= hi`.
    pub const fn above(lo: f64, hi: f64) -> FloatRange {
        FloatRange { lo, hi, lo_open: true }
    }

    /// Whether `v` is allowed.
    pub fn contains(&self, v: f64) -> bool {
        (if self.lo_open { v > self.lo } else { v >= self.lo }) && v <= self.hi
    }

    /// The range as written in messages: `1.0..=500.0`, `> 0.0 and <= 1000.0`.
    pub fn show(&self, style: NumberStyle) -> String {
        if self.lo_open {
            format!("> {} and <= {}", style.fmt(self.lo), style.fmt(self.hi))
        } else {
            format!("{}..={}", style.fmt(self.lo), style.fmt(self.hi))
        }
    }
}

impl From<RangeInclusive<f64>> for FloatRange {
    fn from(r: RangeInclusive<f64>) -> Self {
        FloatRange::closed(*r.start(), *r.end())
    }
}

/// A string as quoted in messages (at most 64 characters, then `...`).
pub fn quote(s: &str) -> String {
    const MAX: usize = 64;
    if s.chars().count() <= MAX {
        format!("{s:?}")
    } else {
        let head: String = s.chars().take(MAX).collect();
        format!("{head:?}...")
    }
}

/// Options as listed in messages: `"fast"`, `"bilinear", "nearest"`.
pub fn quote_options(options: &[&str]) -> String {
    options.iter().map(|o| format!("\"{o}\"")).collect::<Vec<_>>().join(", ")
}

/// A table being read: its dotted name for messages (`camera`,
/// `plane[1]`), its content, and where its header is (for "missing field").
#[derive(Clone)]
pub struct Tab<'d> {
    name: String,
    table: &'d dyn TableLike,
    span: Option<Range<usize>>,
}

impl<'d> Tab<'d> {
    /// A table named `name` in messages; `span` is where a missing field is reported.
    pub fn new(name: impl Into<String>, table: &'d dyn TableLike, span: Option<Range<usize>>) -> Self {
        Tab { name: name.into(), table, span }
    }

    /// Its name in messages.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its content.
    pub fn table(&self) -> &'d dyn TableLike {
        self.table
    }

    /// Where its header (or key) is.
    pub fn span(&self) -> Option<Range<usize>> {
        self.span.clone()
    }

    /// The dotted path of its field `key`: `camera.fx`.
    pub fn field(&self, key: &str) -> String {
        format!("{}.{key}", self.name)
    }

    /// The entry `key` and where it is (its value, else its key); `None`
    /// when absent.
    pub fn get(&self, key: &str) -> Option<(&'d Item, Option<Range<usize>>)> {
        match self.table.get_key_value(key) {
            None | Some((_, Item::None)) => None,
            Some((k, item)) => Some((item, item.span().or_else(|| k.span()))),
        }
    }
}


/// The error of a reader method: the problem has been reported as a
/// diagnostic of the reader (where the caller finds it); nothing more to
/// say at the call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Reported;

/// Reads one TOML file, collecting a diagnostic for every problem.
pub struct TomlReader<'a> {
    path: &'a Path,
    text: &'a str,
    lines: LineIndex<'a>,
    diags: Vec<Diagnostic>,
    numbers: NumberStyle,
}

impl<'a> TomlReader<'a> {
    /// A reader of `text`, the content of `path` (which names the file in
    /// the messages). Numbers are written in [`NumberStyle::Float`].
    pub fn new(path: &'a Path, text: &'a str) -> Self {
        TomlReader { path, text, lines: LineIndex::new(text), diags: Vec::new(), numbers: NumberStyle::Float }
    }

    /// The same reader writing numbers in `style`.
    pub fn with_numbers(mut self, style: NumberStyle) -> Self {
        self.numbers = style;
        self
    }

    /// The file's path, as given.
    pub fn path(&self) -> &'a Path {
        self.path
    }

    /// `v` as the messages write it.
    pub fn num(&self, v: f64) -> String {
        self.numbers.fmt(v)
    }

    /// Parses the text; a syntax error is recorded (`TOML syntax error: ...`
    /// at the parser's position) and gives `None`.
    pub fn parse(&mut self) -> Option<ImDocument<&'a str>> {
        match ImDocument::parse(self.text) {
            Ok(d) => Some(d),
            Err(e) => {
                let msg = e.message().lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("; ");
                self.error(e.span(), DiagnosticKind::Syntax, "", format!("TOML syntax error: {msg}"));
                None
            }
        }
    }

    /// Records a diagnostic at the start of `span`, or without a position;
    /// `field` is the dotted field or table concerned (`""`: none).
    pub fn error(&mut self, span: Option<Range<usize>>, kind: DiagnosticKind, field: &str, message: impl Into<String>) {
        self.diags.push(Diagnostic {
            path: self.path.to_path_buf(),
            location: span.map(|s| self.lines.location(s.start)),
            kind,
            field: if field.is_empty() { None } else { Some(field.to_string()) },
            message: message.into(),
        });
    }

    /// Whether anything was recorded.
    pub fn has_errors(&self) -> bool {
        !self.diags.is_empty()
    }

    /// What was recorded so far, in the order found.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        &self.diags
    }

    /// Whether a diagnostic names `field`.
    pub fn failed(&self, field: &str) -> bool {
        self.diags.iter().any(|d| d.field.as_deref() == Some(field))
    }

    /// Everything recorded, in file order (see [`ConfigError`]).
    pub fn into_error(self) -> ConfigError {
        ConfigError::new(self.diags)
    }

    /// `Ok(value)` when nothing was recorded; a `None` value without a
    /// diagnostic (a reader bug) is an error too, never a panic.
    pub fn finish<T>(self, value: Option<T>) -> Result<T, ConfigError> {
        match value {
            Some(v) if self.diags.is_empty() => Ok(v),
            Some(_) => Err(self.into_error()),
            None if self.diags.is_empty() => Err(ConfigError::single(
                self.path,
                DiagnosticKind::InvalidValue,
                None,
                "internal error: a field was rejected without a message",
            )),
            None => Err(self.into_error()),
        }
    }

    /// A value in words, for "found ..." in wrong-type messages.
    pub fn describe_value(&self, v: &Value) -> String {
        match v {
            Value::String(s) => format!("string {}", quote(s.value())),
            Value::Integer(i) => format!("integer {}", i.value()),
            Value::Float(f) => format!("float {}", self.num(*f.value())),
            Value::Boolean(b) => format!("boolean {}", b.value()),
            Value::Datetime(d) => format!("datetime {}", d.value()),
            Value::Array(_) => "an array".to_string(),
            Value::InlineTable(_) => "an inline table".to_string(),
        }
    }

    /// An entry in words (see [`TomlReader::describe_value`]).
    pub fn describe(&self, item: &Item) -> String {
        match item {
            Item::None => "nothing".to_string(),
            Item::Value(v) => self.describe_value(v),
            Item::Table(_) => "a table".to_string(),
            Item::ArrayOfTables(_) => "an array of tables".to_string(),
        }
    }

    /// Reports every top-level key of `root` that is not a table of
    /// `listed` (named in the message) or `accepted` (tables read by another
    /// crate, not named). `note` may add a remark to the message of a key.
    pub fn reject_unknown_tables(
        &mut self,
        root: &dyn TableLike,
        listed: &[&str],
        accepted: &[&str],
        note: &dyn Fn(&str) -> Option<String>,
    ) {
        for (key, item) in root.iter() {
            if item.is_none() || listed.contains(&key) || accepted.contains(&key) {
                continue;
            }
            let span = root.key(key).and_then(|k| k.span()).or_else(|| item.span());
            let what = if item.is_table_like() { format!("table `[{key}]`") } else { format!("top-level field `{key}`") };
            let expected = match listed {
                [one] => format!("expected only the table `[{one}]`"),
                _ => format!("expected one of the tables: {}", listed.join(", ")),
            };
            let note = note(key).map(|n| format!(" ({n})")).unwrap_or_default();
            self.error(span, DiagnosticKind::UnknownTable, key, format!("unknown {what}; {expected}{note}"));
        }
    }

    /// The table `name` of `root`. When it is absent, `required = Some(more)`
    /// records "missing required table `[name]`" followed by `more`. `None`
    /// when absent or not a table (the latter is recorded).
    pub fn table<'d>(&mut self, root: &'d dyn TableLike, name: &str, required: Option<&str>) -> Option<Tab<'d>> {
        let (key, item) = match root.get_key_value(name) {
            Some((k, i)) if !i.is_none() => (k, i),
            _ => {
                if let Some(more) = required {
                    self.error(None, DiagnosticKind::MissingTable, name, format!("missing required table `[{name}]`{more}"));
                }
                return None;
            }
        };
        let span = item.span().or_else(|| key.span());
        match item.as_table_like() {
            Some(table) => Some(Tab::new(name, table, span)),
            None => {
                let found = self.describe(item);
                self.error(span, DiagnosticKind::WrongType, name, format!("`{name}` must be a table (`[{name}]`), found {found}"));
                None
            }
        }
    }

    /// Reports every key of `t` not in `allowed`.
    pub fn reject_unknown_fields(&mut self, t: &Tab<'_>, allowed: &[&str]) {
        for (k, it) in t.table.iter() {
            if it.is_none() || allowed.contains(&k) {
                continue;
            }
            let span = t.table.key(k).and_then(|k| k.span()).or_else(|| it.span());
            let field = t.field(k);
            self.error(
                span,
                DiagnosticKind::UnknownField,
                &field,
                format!("unknown field `{field}`; expected one of: {}", allowed.join(", ")),
            );
        }
    }

    /// Records "missing required field `t.key` (what) in table `[t]`", at
    /// the table's header.
    pub fn missing(&mut self, t: &Tab<'_>, key: &str, what: &str) {
        let field = t.field(key);
        let msg = format!("missing required field `{field}` ({what}) in table `[{}]`", t.name);
        self.error(t.span(), DiagnosticKind::MissingField, &field, msg);
    }

    /// Records "field `field` must be EXPECTED, found FOUND".
    pub fn wrong_type(&mut self, span: Option<Range<usize>>, field: &str, expected: &str, found: &str) {
        self.error(span, DiagnosticKind::WrongType, field, format!("field `{field}` must be {expected}, found {found}"));
    }

    /// The entry `key` of `t` (`None` for an absent table), or `default`
    /// when absent; `default = None` makes it required (recorded as missing
    /// when its table exists). `Ok(None)`: absent without default.
    fn entry<'d>(
        &mut self,
        t: Option<&Tab<'d>>,
        key: &str,
        what: impl FnOnce() -> String,
        required: bool,
    ) -> Option<(&'d Item, Option<Range<usize>>)> {
        let found = t.and_then(|t| t.get(key));
        if found.is_none() && required {
            if let Some(t) = t {
                self.missing(t, key, &what());
            }
        }
        found
    }

    /// An integer in `range`; `default` when absent (`None`: required).
    pub fn int<'t, 'd: 't>(&mut self, t: impl Into<Option<&'t Tab<'d>>>, key: &str, range: RangeInclusive<i64>, default: Option<i64>) -> Option<i64> {
        let allowed = format!("{}..={}", range.start(), range.end());
        self.int_allowed(t, key, range, &allowed, &format!("an integer in {allowed}"), default)
    }

    /// An integer in `range`, as [`int`](Self::int), with the allowed values
    /// in words for the messages: `allowed` in "is out of range (allowed
    /// ALLOWED)" and "missing ... (integer, allowed ALLOWED)", `expected` in
    /// "must be EXPECTED, found ...". The caller checks any further rule.
    pub fn int_allowed<'t, 'd: 't>(
        &mut self,
        t: impl Into<Option<&'t Tab<'d>>>,
        key: &str,
        range: RangeInclusive<i64>,
        allowed: &str,
        expected: &str,
        default: Option<i64>,
    ) -> Option<i64> {
        let t = t.into();
        let Some((item, span)) = self.entry(t, key, || format!("integer, allowed {allowed}"), default.is_none()) else {
            return default;
        };
        let field = field_of(t, key);
        match item {
            Item::Value(Value::Integer(i)) if range.contains(i.value()) => Some(*i.value()),
            Item::Value(Value::Integer(i)) => {
                let msg = format!("field `{field}` = {} is out of range (allowed {allowed})", i.value());
                self.error(span, DiagnosticKind::OutOfRange, &field, msg);
                None
            }
            other => {
                let found = self.describe(other);
                self.wrong_type(span, &field, expected, &found);
                None
            }
        }
    }

    /// A number (a TOML float, or an integer) in `range`; `default` when
    /// absent (`None`: required).
    pub fn float<'t, 'd: 't>(&mut self, t: impl Into<Option<&'t Tab<'d>>>, key: &str, range: FloatRange, default: Option<f64>) -> Option<f64> {
        let t = t.into();
        let allowed = range.show(self.numbers);
        let Some((item, span)) = self.entry(t, key, || format!("float, allowed {allowed}"), default.is_none()) else {
            return default;
        };
        let field = field_of(t, key);
        let v = match item {
            Item::Value(Value::Float(f)) => *f.value(),
            Item::Value(Value::Integer(i)) => *i.value() as f64,
            other => {
                let found = self.describe(other);
                self.wrong_type(span, &field, &format!("a number in {allowed}"), &found);
                return None;
            }
        };
        if range.contains(v) {
            Some(v)
        } else {
            let msg = format!("field `{field}` = {} is out of range (allowed {allowed})", self.num(v));
            self.error(span, DiagnosticKind::OutOfRange, &field, msg);
            None
        }
    }

    /// An optional number in `range`: `Ok(None)` when absent, `Err(Reported)`
    /// after a diagnostic.
    pub fn opt_float(&mut self, t: &Tab<'_>, key: &str, range: FloatRange) -> Result<Option<f64>, Reported> {
        if t.get(key).is_none() {
            return Ok(None);
        }
        self.float(t, key, range, None).map(Some).ok_or(Reported)
    }

    /// A boolean; `default` when absent (`None`: required).
    pub fn bool<'t, 'd: 't>(&mut self, t: impl Into<Option<&'t Tab<'d>>>, key: &str, default: Option<bool>) -> Option<bool> {
        let t = t.into();
        let Some((item, span)) = self.entry(t, key, || "boolean, true or false".to_string(), default.is_none()) else {
            return default;
        };
        match item {
            Item::Value(Value::Boolean(b)) => Some(*b.value()),
            other => {
                let found = self.describe(other);
                self.wrong_type(span, &field_of(t, key), "a boolean (true or false)", &found);
                None
            }
        }
    }

    /// A string and where it is: `Ok(None)` when absent, `Err(Reported)` after a
    /// wrong-type diagnostic ("must be EXPECTED").
    #[allow(clippy::type_complexity)]
    pub fn string<'t, 'd: 't>(
        &mut self,
        t: impl Into<Option<&'t Tab<'d>>>,
        key: &str,
        expected: &str,
    ) -> Result<Option<(&'d str, Option<Range<usize>>)>, Reported> {
        let t = t.into();
        match t.and_then(|t| t.get(key)) {
            None => Ok(None),
            Some((Item::Value(Value::String(s)), span)) => Ok(Some((s.value().as_str(), span))),
            Some((other, span)) => {
                let found = self.describe(other);
                self.wrong_type(span, &field_of(t, key), expected, &found);
                Err(Reported)
            }
        }
    }

    /// A string that is one of `options`; `default` when absent (`None`: required).
    pub fn choice<'o, 't, 'd: 't>(
        &mut self,
        t: impl Into<Option<&'t Tab<'d>>>,
        key: &str,
        options: &[&'o str],
        default: Option<&'o str>,
    ) -> Option<&'o str> {
        let t = t.into();
        let list = quote_options(options);
        let field = field_of(t, key);
        match self.string(t, key, &format!("a string, one of: {list}")) {
            Err(Reported) => None,
            Ok(None) => {
                if default.is_none() {
                    if let Some(t) = t {
                        self.missing(t, key, &format!("string, one of: {list}"));
                    }
                }
                default
            }
            Ok(Some((s, span))) => match options.iter().find(|o| **o == s) {
                Some(o) => Some(*o),
                None => {
                    let msg = format!("field `{field}` = {} is not allowed (allowed one of: {list})", quote(s));
                    self.error(span, DiagnosticKind::InvalidValue, &field, msg);
                    None
                }
            },
        }
    }

    /// An array of exactly `N` numbers, each in `range`, and where it is:
    /// `Ok(None)` when absent, `Err(Reported)` after a diagnostic.
    #[allow(clippy::type_complexity)]
    pub fn float_array<const N: usize>(&mut self, t: &Tab<'_>, key: &str, range: FloatRange) -> Result<Option<([f64; N], Option<Range<usize>>)>, Reported> {
        let field = t.field(key);
        let each = format!("a number in {}", range.show(self.numbers));
        let expected = format!("an array of {N} numbers, each in {}", range.show(self.numbers));
        let Some((item, span)) = t.get(key) else {
            return Ok(None);
        };
        let Some(arr) = item.as_array() else {
            let found = self.describe(item);
            self.wrong_type(span, &field, &expected, &found);
            return Err(Reported);
        };
        if arr.len() != N {
            self.error(span, DiagnosticKind::WrongType, &field, format!("field `{field}` must be {expected}, found {} elements", arr.len()));
            return Err(Reported);
        }
        let mut out = [0.0; N];
        let mut ok = true;
        for (i, v) in arr.iter().enumerate() {
            let vspan = v.span().or_else(|| span.clone());
            let fi = format!("{field}[{i}]");
            let x = match v {
                Value::Float(f) => *f.value(),
                Value::Integer(n) => *n.value() as f64,
                other => {
                    let found = self.describe_value(other);
                    self.wrong_type(vspan, &fi, &each, &found);
                    ok = false;
                    continue;
                }
            };
            if !range.contains(x) {
                let msg = format!("field `{fi}` = {} is out of range (allowed {})", self.num(x), range.show(self.numbers));
                self.error(vspan, DiagnosticKind::OutOfRange, &fi, msg);
                ok = false;
                continue;
            }
            out[i] = x;
        }
        if ok {
            Ok(Some((out, span)))
        } else {
            Err(Reported)
        }
    }
}

/// The dotted path of `key` in `t` (just `key` without a table).
fn field_of(t: Option<&Tab<'_>>, key: &str) -> String {
    t.map_or_else(|| key.to_string(), |t| t.field(key))
}

/// Reads the text of a config file: an unreadable file (`cannot read WHAT:
/// ...`) or one that is not UTF-8 text is an error without a position.
pub fn read_text(path: &Path, what: &str) -> Result<String, ConfigError> {
    let bytes = std::fs::read(path)
        .map_err(|e| ConfigError::single(path, DiagnosticKind::Io, None, format!("cannot read {what}: {e}")))?;
    String::from_utf8(bytes).map_err(|e| utf8_error(path, e.as_bytes(), e.utf8_error().valid_up_to()))
}

/// "the file is not valid UTF-8 text (first invalid byte at offset N, line L)".
pub(crate) fn utf8_error(path: &Path, bytes: &[u8], at: usize) -> ConfigError {
    let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
    ConfigError::single(
        path,
        DiagnosticKind::Utf8,
        None,
        format!("the file is not valid UTF-8 text (first invalid byte at offset {at}, line {line})"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const PATH: &str = "dir/x.toml";

    /// Reads `[t]` of `text` with `read`, returning the messages.
    fn messages(text: &str, read: impl FnOnce(&mut TomlReader<'_>, Option<&Tab<'_>>)) -> Vec<String> {
        let mut r = TomlReader::new(Path::new(PATH), text);
        let doc = r.parse().expect("valid TOML");
        let t = r.table(doc.as_table(), "t", Some(""));
        read(&mut r, t.as_ref());
        match r.finish(Some(())) {
            Ok(()) => vec![],
            Err(e) => e.to_string().lines().map(str::to_string).collect(),
        }
    }

    #[test]
    fn unknown_key_names_file_line_column_and_the_keys() {
        let m = messages("[t]\na = 1\n  bee = 2\n", |r, t| r.reject_unknown_fields(t.unwrap(), &["a", "b"]));
        assert_eq!(m, ["dir/x.toml:3:3: unknown field `t.bee`; expected one of: a, b"]);
        let mut r = TomlReader::new(Path::new(PATH), "[t]\n[u]\nx = 1\nv = 2\n");
        let doc = r.parse().unwrap();
        r.reject_unknown_tables(doc.as_table(), &["t"], &["v"], &|k| (k == "u").then(|| "a note".to_string()));
        assert_eq!(r.into_error().to_string(), "dir/x.toml:2:2: unknown table `[u]`; expected only the table `[t]` (a note)");
        let mut r = TomlReader::new(Path::new(PATH), "x = 1\n[t]\n");
        let doc = r.parse().unwrap();
        r.reject_unknown_tables(doc.as_table(), &["t", "s"], &[], &|_| None);
        let e = r.into_error();
        assert_eq!(e.to_string(), "dir/x.toml:1:1: unknown top-level field `x`; expected one of the tables: t, s");
        assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::UnknownTable);
    }

    #[test]
    fn wrong_types_say_what_was_expected_and_found() {
        let m = messages("[t]\ni = 1.5\nf = \"x\"\nb = 1\nc = [1]\nn = true\n", |r, t| {
            assert_eq!(r.int(t, "i", 0..=9, Some(3)), None);
            assert_eq!(r.float(t, "f", FloatRange::closed(0.0, 1.0), None), None);
            assert_eq!(r.bool(t, "b", Some(false)), None);
            assert_eq!(r.choice(t, "c", &["p", "q"], None), None);
            assert_eq!(r.float_array::<2>(t.unwrap(), "n", FloatRange::closed(0.0, 1.0)), Err(Reported));
        });
        assert_eq!(
            m,
            [
                "dir/x.toml:2:5: field `t.i` must be an integer in 0..=9, found float 1.5",
                "dir/x.toml:3:5: field `t.f` must be a number in 0.0..=1.0, found string \"x\"",
                "dir/x.toml:4:5: field `t.b` must be a boolean (true or false), found integer 1",
                "dir/x.toml:5:5: field `t.c` must be a string, one of: \"p\", \"q\", found an array",
                "dir/x.toml:6:5: field `t.n` must be an array of 2 numbers, each in 0.0..=1.0, found boolean true",
            ]
        );
        let mut r = TomlReader::new(Path::new(PATH), "t = 3\n");
        let doc = r.parse().unwrap();
        assert!(r.table(doc.as_table(), "t", None).is_none());
        assert_eq!(r.into_error().to_string(), "dir/x.toml:1:5: `t` must be a table (`[t]`), found integer 3");
    }

    #[test]
    fn out_of_range_values_name_the_allowed_range() {
        let m = messages("[t]\ni = 10\nf = nan\ng = 0\nc = \"r\"\na = [0.5, 2]\n", |r, t| {
            assert_eq!(r.int(t, "i", 0..=9, None), None);
            assert_eq!(r.float(t, "f", FloatRange::closed(0.01, 5.0), None), None);
            assert_eq!(r.float(t, "g", FloatRange::above(0.0, 5.0), None), None);
            assert_eq!(r.choice(t, "c", &["p", "q"], None), None);
            assert_eq!(r.float_array::<2>(t.unwrap(), "a", FloatRange::closed(0.0, 1.0)), Err(Reported));
        });
        assert_eq!(
            m,
            [
                "dir/x.toml:2:5: field `t.i` = 10 is out of range (allowed 0..=9)",
                "dir/x.toml:3:5: field `t.f` = NaN is out of range (allowed 0.01..=5.0)",
                "dir/x.toml:4:5: field `t.g` = 0.0 is out of range (allowed > 0.0 and <= 5.0)",
                "dir/x.toml:5:5: field `t.c` = \"r\" is not allowed (allowed one of: \"p\", \"q\")",
                "dir/x.toml:6:11: field `t.a[1]` = 2.0 is out of range (allowed 0.0..=1.0)",
            ]
        );
        // the plain style writes integral numbers without a fraction
        let mut r = TomlReader::new(Path::new(PATH), "[t]\nf = -3\n").with_numbers(NumberStyle::Plain);
        let doc = r.parse().unwrap();
        let t = r.table(doc.as_table(), "t", None);
        assert_eq!(r.float(t.as_ref(), "f", FloatRange::above(0.0, 1e5), None), None);
        assert_eq!(r.into_error().to_string(), "dir/x.toml:2:5: field `t.f` = -3 is out of range (allowed > 0 and <= 100000)");
    }

    #[test]
    fn values_defaults_and_missing_fields() {
        let mut values = None;
        let m = messages("[t]\ni = 0x10\nf = 2\nb = true\nc = \"q\"\na = [1, -0.5]\n", |r, t| {
            values = Some((
                r.int(t, "i", 0..=99, None),
                r.float(t, "f", FloatRange::closed(0.0, 5.0), None),
                r.bool(t, "b", None),
                r.choice(t, "c", &["p", "q"], None),
                r.float_array::<2>(t.unwrap(), "a", FloatRange::closed(-1.0, 1.0)).map(|a| a.map(|a| a.0)),
                r.int(t, "absent", 0..=9, Some(7)),
                r.opt_float(t.unwrap(), "absent", FloatRange::closed(0.0, 1.0)),
            ));
        });
        assert!(m.is_empty(), "{m:?}");
        assert_eq!(values, Some((Some(16), Some(2.0), Some(true), Some("q"), Ok(Some([1.0, -0.5])), Some(7), Ok(None))));
        let m = messages("[t]\n", |r, t| {
            assert_eq!(r.int(t, "i", 1..=2, None), None);
            assert_eq!(r.choice(t, "c", &["p"], None), None);
            // without the table, a required field is not reported again
            assert_eq!(r.int(None, "i", 1..=2, None), None);
        });
        assert_eq!(
            m,
            [
                "dir/x.toml:1:1: missing required field `t.i` (integer, allowed 1..=2) in table `[t]`",
                "dir/x.toml:1:1: missing required field `t.c` (string, one of: \"p\") in table `[t]`",
            ]
        );
        let m = messages("", |_, _| {});
        assert_eq!(m, ["dir/x.toml: missing required table `[t]`"]);
    }

    #[test]
    fn syntax_errors_and_file_order() {
        let mut r = TomlReader::new(Path::new(PATH), "[t]\nx = \n");
        assert!(r.parse().is_none());
        let e = r.into_error();
        assert!(e.to_string().starts_with("dir/x.toml:2:5: TOML syntax error: "), "{e}");
        assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::Syntax);
        // diagnostics come out in file order, those without a position last
        let mut r = TomlReader::new(Path::new(PATH), "[t]\na = 1\nb = 2\n");
        let doc = r.parse().unwrap();
        let t = r.table(doc.as_table(), "t", None);
        r.error(None, DiagnosticKind::Conflict, "", "no position");
        assert_eq!(r.int(t.as_ref(), "b", 5..=6, None), None);
        assert_eq!(r.int(t.as_ref(), "a", 5..=6, None), None);
        assert!(r.failed("t.a") && !r.failed("t.c"));
        let s = r.into_error().to_string();
        let lines: Vec<&str> = s.lines().collect();
        assert!(lines[0].starts_with("dir/x.toml:2:5:") && lines[1].starts_with("dir/x.toml:3:5:"), "{s}");
        assert_eq!(lines[2], "dir/x.toml: no position");
    }

    #[test]
    fn unreadable_and_non_utf8_files() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.toml");
        std::fs::write(&p, b"[t]\nname = \"\xff\"\n").unwrap();
        let e = read_text(&p, "config file").unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("{}: the file is not valid UTF-8 text (first invalid byte at offset 12, line 2)", p.display())
        );
        let e = read_text(&dir.path().join("none.toml"), "scene file").unwrap_err();
        assert!(e.to_string().contains("none.toml: cannot read scene file: "), "{e}");
        assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::Io);
    }
}
