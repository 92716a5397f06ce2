//! The field descriptions of the hardware schema: one struct per field
//! type (its table, key, range, default and meaning), how each reads itself
//! through the shared [`TomlReader`], and the violated rules between fields.
//! A leaf of the crate: the schema ([`crate::schema`]) and every core's
//! tables (`cores/`) are made of these.

use std::ops::RangeInclusive;

use toml_edit::TableLike;

use crate::error::DiagnosticKind;
use crate::reader::{FloatRange, Tab, TomlReader};

/// An integer field: TOML integer, within `range` (inclusive).
#[derive(Debug, Clone, PartialEq)]
pub struct IntField {
    /// The table it lives in (`fast`).
    pub table: &'static str,
    /// Its key in that table (`threshold`).
    pub key: &'static str,
    /// Allowed values, inclusive.
    pub range: RangeInclusive<i64>,
    /// The value used when the field is absent; `None` means required.
    pub default: Option<i64>,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// A floating-point field: TOML float (an integer is accepted too), within
/// `range` (inclusive; NaN and infinities are out of range).
#[derive(Debug, Clone, PartialEq)]
pub struct FloatField {
    /// The table it lives in.
    pub table: &'static str,
    /// Its key in that table.
    pub key: &'static str,
    /// Allowed values, inclusive.
    pub range: RangeInclusive<f64>,
    /// The value used when the field is absent; `None` means required.
    pub default: Option<f64>,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// A design-name field: TOML string matching [`NAME_PATTERN`], not a
/// Verilog/SystemVerilog keyword. Always required.
#[derive(Debug, Clone, PartialEq)]
pub struct NameField {
    /// The table it lives in.
    pub table: &'static str,
    /// Its key in that table.
    pub key: &'static str,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// A boolean field: TOML boolean (`true` or `false`).
#[derive(Debug, Clone, PartialEq)]
pub struct BoolField {
    /// The table it lives in (`fast`).
    pub table: &'static str,
    /// Its key in that table (`pixel_output`).
    pub key: &'static str,
    /// The value used when the field is absent; `None` means required.
    pub default: Option<bool>,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// A choice field: TOML string, one of `options`.
#[derive(Debug, Clone, PartialEq)]
pub struct ChoiceField {
    /// The table it lives in.
    pub table: &'static str,
    /// Its key in that table.
    pub key: &'static str,
    /// Allowed values.
    pub options: &'static [&'static str],
    /// The value used when the field is absent; `None` means required.
    pub default: Option<&'static str>,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// The pattern a design name must match.
pub const NAME_PATTERN: &str = "^[a-z][a-z0-9_]{0,39}$";

/// Maximum length of a design name, in bytes (all ASCII).
pub const NAME_MAX_LEN: usize = 40;

/// A field of any type, for listing the schema.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FieldSpec {
    /// An integer field.
    Int(&'static IntField),
    /// A float field.
    Float(&'static FloatField),
    /// A design-name field.
    Name(&'static NameField),
    /// A choice field.
    Choice(&'static ChoiceField),
    /// A boolean field.
    Bool(&'static BoolField),
}

/// A table of the schema.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TableSpec {
    /// Its name (`fast` for `[fast]`).
    pub name: &'static str,
    /// When it is required.
    pub required: &'static str,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// Formats a float so that it always reads as a float (`100.0`, `1e300`).
pub(crate) fn fmt_float(v: f64) -> String {
    crate::reader::NumberStyle::Float.fmt(v)
}

impl FieldSpec {
    /// The table the field lives in.
    pub fn table(&self) -> &'static str {
        match self {
            FieldSpec::Int(f) => f.table,
            FieldSpec::Float(f) => f.table,
            FieldSpec::Name(f) => f.table,
            FieldSpec::Choice(f) => f.table,
            FieldSpec::Bool(f) => f.table,
        }
    }

    /// The field's key in its table.
    pub fn key(&self) -> &'static str {
        match self {
            FieldSpec::Int(f) => f.key,
            FieldSpec::Float(f) => f.key,
            FieldSpec::Name(f) => f.key,
            FieldSpec::Choice(f) => f.key,
            FieldSpec::Bool(f) => f.key,
        }
    }

    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table(), self.key())
    }

    /// The TOML type, in words.
    pub fn type_name(&self) -> &'static str {
        match self {
            FieldSpec::Int(_) => "integer",
            FieldSpec::Float(_) => "float",
            FieldSpec::Name(_) | FieldSpec::Choice(_) => "string",
            FieldSpec::Bool(_) => "boolean",
        }
    }

    /// The default, or `required`.
    pub fn default_str(&self) -> String {
        match self {
            FieldSpec::Int(f) => f.default.map(|d| d.to_string()),
            FieldSpec::Float(f) => f.default.map(fmt_float),
            FieldSpec::Name(_) => None,
            FieldSpec::Choice(f) => f.default.map(|d| format!("\"{d}\"")),
            FieldSpec::Bool(f) => f.default.map(|d| d.to_string()),
        }
        .unwrap_or_else(|| "required".to_string())
    }

    /// The allowed values, as in the messages.
    pub fn allowed_str(&self) -> String {
        match self {
            FieldSpec::Int(f) => f.allowed(),
            FieldSpec::Float(f) => f.allowed(),
            FieldSpec::Name(_) => format!("`{NAME_PATTERN}`, not a Verilog/SystemVerilog keyword"),
            FieldSpec::Choice(f) => f.allowed(),
            FieldSpec::Bool(f) => f.allowed().to_string(),
        }
    }

    /// The one-line meaning.
    pub fn meaning(&self) -> &'static str {
        match self {
            FieldSpec::Int(f) => f.meaning,
            FieldSpec::Float(f) => f.meaning,
            FieldSpec::Name(f) => f.meaning,
            FieldSpec::Choice(f) => f.meaning,
            FieldSpec::Bool(f) => f.meaning,
        }
    }
}

impl IntField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
    /// The allowed range as written in messages: `9..=12`.
    pub fn allowed(&self) -> String {
        format!("{}..={}", self.range.start(), self.range.end())
    }
}

impl FloatField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
    /// The allowed range as written in messages: `1.0..=500.0`.
    pub fn allowed(&self) -> String {
        format!(
            "{}..={}",
            fmt_float(*self.range.start()),
            fmt_float(*self.range.end())
        )
    }
}

impl NameField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
}

impl ChoiceField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
    /// The allowed values as written in messages: `"fast"`.
    pub fn allowed(&self) -> String {
        self.options
            .iter()
            .map(|o| format!("\"{o}\""))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl BoolField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
    /// The allowed values as written in messages: `true or false`.
    pub fn allowed(&self) -> &'static str {
        "true or false"
    }
}

impl IntField {
    /// Reads the field from its table `t` (`None`: the table is absent).
    pub fn read(&self, r: &mut TomlReader<'_>, t: Option<&Tab<'_>>) -> Option<i64> {
        r.int(t, self.key, self.range.clone(), self.default)
    }
}

impl FloatField {
    /// Reads the field from its table `t` (`None`: the table is absent).
    pub fn read(&self, r: &mut TomlReader<'_>, t: Option<&Tab<'_>>) -> Option<f64> {
        r.float(t, self.key, FloatRange::from(self.range.clone()), self.default)
    }
}

impl BoolField {
    /// Reads the field from its table `t` (`None`: the table is absent).
    pub fn read(&self, r: &mut TomlReader<'_>, t: Option<&Tab<'_>>) -> Option<bool> {
        r.bool(t, self.key, self.default)
    }
}

impl ChoiceField {
    /// Reads the field from its table `t` (`None`: the table is absent).
    pub fn read(&self, r: &mut TomlReader<'_>, t: Option<&Tab<'_>>) -> Option<&'static str> {
        r.choice(t, self.key, self.options, self.default)
    }
}

/// The keys of `table` among `fields`, in order (for "expected one of").
pub fn keys_of(fields: &[FieldSpec], table: &str) -> Vec<&'static str> {
    fields.iter().filter(|f| f.table() == table).map(|f| f.key()).collect()
}

/// " (with `width` and `height`)": the required fields of `table` among
/// `fields`, for "missing required table" (empty when there are none).
pub fn needs_of(fields: &[FieldSpec], table: &str) -> String {
    let needs: Vec<String> = fields
        .iter()
        .filter(|f| f.table() == table && f.default_str() == "required")
        .map(|f| format!("`{}`", f.key()))
        .collect();
    if needs.is_empty() {
        String::new()
    } else {
        format!(" (with {})", needs.join(" and "))
    }
}

/// Reads the table `name` of `root` whose fields are those of `fields` in
/// that table: unknown keys are reported; `required` reports it when absent.
pub fn read_table<'d>(
    r: &mut TomlReader<'_>,
    root: &'d dyn TableLike,
    fields: &[FieldSpec],
    name: &str,
    required: bool,
) -> Option<Tab<'d>> {
    let needs = needs_of(fields, name);
    let t = r.table(root, name, required.then_some(needs.as_str()))?;
    r.reject_unknown_fields(&t, &keys_of(fields, name));
    Some(t)
}

/// A violated rule between fields.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CrossError {
    /// The fields to point at, best first (a diagnostic is placed at the
    /// first one written in the file, else at its table header).
    pub blame: &'static [&'static str],
    /// Every field the rule involves, for labelling overrides.
    pub involves: &'static [&'static str],
    /// The message (it names the fields and the limit).
    pub message: String,
}

/// Reports violated rules between fields. Each is placed at its first
/// blamed field whose table is present: at the field when it is written,
/// else at the table header; without a position when no such table is.
pub fn report_cross_errors(r: &mut TomlReader<'_>, errors: Vec<CrossError>, tables: &[Option<&Tab<'_>>]) {
    for e in errors {
        let at = e.blame.iter().find_map(|path| {
            let (table, key) = path.split_once('.').unwrap_or((path, ""));
            let t = tables.iter().flatten().find(|t| t.name() == table)?;
            Some((*path, t.get(key).map_or_else(|| t.span(), |(_, span)| span)))
        });
        let (field, span) = at.unwrap_or((e.blame.first().copied().unwrap_or(""), None));
        r.error(span, DiagnosticKind::Conflict, field, e.message);
    }
}
