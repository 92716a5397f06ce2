//! The field descriptions of the hardware schema: one struct per field
//! type (its table, key, range, default and meaning), how each reads itself
//! through the shared [`TomlReader`], and the violated rules between fields.
//! A leaf of the crate: the schema ([`crate::schema`]) and every core's
//! tables (`cores/`) are made of these.

use std::ops::RangeInclusive;

use toml_edit::TableLike;

use crate::error::DiagnosticKind;
use crate::reader::{FloatRange, Tab, TomlReader};

/// An integer field: TOML integer, within `range` (inclusive), and a power
/// of two when `power_of_two` is set.
#[derive(Debug, Clone, PartialEq)]
pub struct IntField {
    /// The table it lives in (`fast`).
    pub table: &'static str,
    /// Its key in that table (`threshold`).
    pub key: &'static str,
    /// Allowed values, inclusive.
    pub range: RangeInclusive<i64>,
    /// Only the powers of two of `range` are allowed.
    pub power_of_two: bool,
    /// The value used when the field is absent; `None` means required.
    pub default: Option<i64>,
    /// One-line meaning, for docs.
    pub meaning: &'static str,
}

/// An integer-array field: a TOML array of exactly `len` integers, each in
/// `each` (and a power of two when `power_of_two` is set), whose product is
/// `product` when that is set.
#[derive(Debug, Clone, PartialEq)]
pub struct IntArrayField {
    /// The table it lives in (`eventor`).
    pub table: &'static str,
    /// Its key in that table (`brick`).
    pub key: &'static str,
    /// The number of elements.
    pub len: usize,
    /// Allowed values of each element, inclusive.
    pub each: RangeInclusive<i64>,
    /// Only powers of two are allowed as elements.
    pub power_of_two: bool,
    /// The product the elements must have, if any.
    pub product: Option<i64>,
    /// The value used when the field is absent (`len` elements); `None`
    /// means required.
    pub default: Option<&'static [i64]>,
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
    /// An integer-array field.
    IntArray(&'static IntArrayField),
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
            FieldSpec::IntArray(f) => f.table,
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
            FieldSpec::IntArray(f) => f.key,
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
            FieldSpec::IntArray(_) => "array of integers",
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
            FieldSpec::IntArray(f) => f.default.map(fmt_int_array),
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
            FieldSpec::IntArray(f) => f.allowed(),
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
            FieldSpec::IntArray(f) => f.meaning,
        }
    }
}

impl IntField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
    /// The allowed values as written in messages: `9..=12`, or `a power of
    /// two in 64..=16384`.
    pub fn allowed(&self) -> String {
        let range = format!("{}..={}", self.range.start(), self.range.end());
        if self.power_of_two {
            format!("a power of two in {range}")
        } else {
            range
        }
    }
    /// Whether `v` is allowed.
    pub fn allows(&self, v: i64) -> bool {
        self.range.contains(&v) && (!self.power_of_two || is_power_of_two(v))
    }
}

impl IntArrayField {
    /// The dotted path, `table.key`.
    pub fn path(&self) -> String {
        format!("{}.{}", self.table, self.key)
    }
    /// The allowed values as written in messages: `3 powers of two in
    /// 1..=16 whose product is 16`.
    pub fn allowed(&self) -> String {
        let what = if self.power_of_two { "powers of two" } else { "integers" };
        let mut s = format!("{} {what} in {}..={}", self.len, self.each.start(), self.each.end());
        if let Some(p) = self.product {
            s.push_str(&format!(" whose product is {p}"));
        }
        s
    }
    /// Whether `v` is allowed (its length, each element, the product).
    pub fn allows(&self, v: &[i64]) -> bool {
        v.len() == self.len
            && v.iter().all(|&x| self.each.contains(&x) && (!self.power_of_two || is_power_of_two(x)))
            && self.product.map_or(true, |p| v.iter().try_fold(1i64, |a, &x| a.checked_mul(x)) == Some(p))
    }
}

/// `v` is 1, 2, 4, ... (no negative number is).
fn is_power_of_two(v: i64) -> bool {
    v > 0 && (v as u64).is_power_of_two()
}

/// An integer array as written in TOML and messages: `[2, 2, 4]`.
pub fn fmt_int_array(v: &[i64]) -> String {
    format!("[{}]", v.iter().map(i64::to_string).collect::<Vec<_>>().join(", "))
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
    /// Reads the field from its table `t` (`None`: the table is absent). A
    /// value in range that is not a power of two, for a power-of-two
    /// field, is reported at the value: "field `eventor.cache_lines` = 3000
    /// is not allowed (a power of two in 64..=16384)".
    pub fn read(&self, r: &mut TomlReader<'_>, t: Option<&Tab<'_>>) -> Option<i64> {
        if !self.power_of_two {
            return r.int(t, self.key, self.range.clone(), self.default);
        }
        let allowed = self.allowed();
        let expected = format!("an integer, {allowed}");
        let v = r.int_allowed(t, self.key, self.range.clone(), &allowed, &expected, self.default)?;
        if self.allows(v) {
            return Some(v);
        }
        let span = t.and_then(|t| t.get(self.key)).and_then(|(_, span)| span);
        let msg = format!("field `{}` = {v} is not allowed ({allowed})", self.path());
        r.error(span, DiagnosticKind::InvalidValue, &self.path(), msg);
        None
    }
}

impl IntArrayField {
    /// Reads the field from its table `t` (`None`: the table is absent):
    /// the default when absent (`None` after "missing" when required); a
    /// value that is not an array of `len` integers is a type error at the
    /// value (an element at the element), an array of integers that is not
    /// allowed is reported at the array: "field `eventor.brick` = [2, 2, 2]
    /// is not allowed (3 powers of two in 1..=16 whose product is 16)".
    pub fn read(&self, r: &mut TomlReader<'_>, t: Option<&Tab<'_>>) -> Option<Vec<i64>> {
        let field = self.path();
        let expected = format!("an array of {} integers ({})", self.len, self.allowed());
        let Some((item, span)) = t.and_then(|t| t.get(self.key)) else {
            if self.default.is_none() {
                if let Some(t) = t {
                    r.missing(t, self.key, &format!("array of integers, allowed {}", self.allowed()));
                }
            }
            return self.default.map(<[i64]>::to_vec);
        };
        let Some(arr) = item.as_array() else {
            let found = r.describe(item);
            r.wrong_type(span, &field, &expected, &found);
            return None;
        };
        let mut out = Vec::with_capacity(arr.len());
        for (i, v) in arr.iter().enumerate() {
            match v {
                toml_edit::Value::Integer(n) => out.push(*n.value()),
                other => {
                    let found = r.describe_value(other);
                    r.wrong_type(v.span().or_else(|| span.clone()), &format!("{field}[{i}]"), "an integer", &found);
                }
            }
        }
        if out.len() != arr.len() {
            return None;
        }
        if self.allows(&out) {
            return Some(out);
        }
        let msg = format!("field `{field}` = {} is not allowed ({})", fmt_int_array(&out), self.allowed());
        let kind = if out.len() == self.len { DiagnosticKind::InvalidValue } else { DiagnosticKind::WrongType };
        r.error(span, kind, &field, msg);
        None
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

#[cfg(test)]
mod tests {
    use super::*;

    const POW2: IntField =
        IntField { table: "t", key: "n", range: 4..=64, power_of_two: true, default: Some(8), meaning: "" };
    const ARR: IntArrayField = IntArrayField {
        table: "t",
        key: "a",
        len: 2,
        each: 1..=8,
        power_of_two: false,
        product: None,
        default: None,
        meaning: "",
    };

    #[test]
    fn power_of_two_integers() {
        assert_eq!(POW2.allowed(), "a power of two in 4..=64");
        let ok: Vec<i64> = (-8..=100).filter(|&v| POW2.allows(v)).collect();
        assert_eq!(ok, [4, 8, 16, 32, 64]);
        let plain = IntField { power_of_two: false, ..POW2 };
        assert_eq!(plain.allowed(), "4..=64");
        assert!(plain.allows(5) && !plain.allows(65));
    }

    #[test]
    fn integer_arrays() {
        assert_eq!(ARR.allowed(), "2 integers in 1..=8");
        assert!(ARR.allows(&[1, 8]) && !ARR.allows(&[0, 1]) && !ARR.allows(&[1]) && !ARR.allows(&[1, 2, 3]));
        let p = IntArrayField { power_of_two: true, product: Some(8), ..ARR };
        assert_eq!(p.allowed(), "2 powers of two in 1..=8 whose product is 8");
        assert!(p.allows(&[2, 4]) && p.allows(&[8, 1]) && !p.allows(&[2, 2]) && !p.allows(&[3, 3]));
        assert_eq!(fmt_int_array(&[2, 2, 4]), "[2, 2, 4]");
        assert_eq!(FieldSpec::IntArray(&ARR).default_str(), "required");
        assert_eq!(FieldSpec::IntArray(&ARR).path(), "t.a");
    }
}
