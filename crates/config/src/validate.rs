//! The validator: one generic field reader used for every field of the schema.
//!
//! Every read records a diagnostic instead of stopping, so a file's problems
//! are all reported at once.

use std::ops::Range;
use std::path::Path;

use toml_edit::{ImDocument, Item, TableLike, Value};

use crate::error::{ConfigError, Diagnostic, DiagnosticKind};
use crate::keywords::is_hdl_keyword;
use crate::schema::{
    fmt_float, BoolField, ChoiceField, CoreKind, FloatField, IntField, NameField, DESIGN_CLOCK_MHZ,
    DESIGN_CORE, DESIGN_NAME, FAST_ARC_LENGTH, FAST_PIXEL_OUTPUT, FAST_THRESHOLD, FIELDS,
    IMAGE_HEIGHT, IMAGE_WIDTH, MAX_TILES, MAX_TILE_COLUMNS, NAME_MAX_LEN, NAME_PATTERN, TABLES,
    TESSELLATION_ENABLED, TESSELLATION_TILE_HEIGHT, TESSELLATION_TILE_WIDTH,
};
use crate::source::LineIndex;
use crate::{ConfigFile, FastConfig, HardwareConfig, ImageConfig, TessellationConfig};

/// What a hardware config needs, for the "neither table" error.
const HARDWARE_NEEDS: &str = "a hardware config needs a `[design]` table (with `name` and `core`) \
     and an `[image]` table (with `width` and `height`); a scene description needs a `[scene]` table";

/// A table of the config being read.
pub(crate) struct TableRef<'d> {
    name: &'static str,
    table: &'d dyn TableLike,
    /// Where to point for "missing field" errors: the header or the key.
    span: Option<Range<usize>>,
}

/// Collects diagnostics while reading one file.
pub(crate) struct Reader<'a> {
    path: &'a Path,
    lines: LineIndex<'a>,
    diags: Vec<Diagnostic>,
}

/// A string value and where it is.
type StrAt<'d> = (&'d str, Option<Range<usize>>);

/// A field as found in its table.
enum Found<'d> {
    Absent,
    Value(&'d Value, Option<Range<usize>>),
    /// A table or array of tables where a plain value was expected.
    Other(&'d Item, Option<Range<usize>>),
}

fn truncate(s: &str) -> String {
    const MAX: usize = 64;
    if s.chars().count() <= MAX {
        format!("{s:?}")
    } else {
        let head: String = s.chars().take(MAX).collect();
        format!("{head:?}...")
    }
}

/// A value in words, for "found ..." in wrong-type messages.
fn describe_value(v: &Value) -> String {
    match v {
        Value::String(s) => format!("string {}", truncate(s.value())),
        Value::Integer(i) => format!("integer {}", i.value()),
        Value::Float(f) => format!("float {}", fmt_float(*f.value())),
        Value::Boolean(b) => format!("boolean {}", b.value()),
        Value::Datetime(d) => format!("datetime {}", d.value()),
        Value::Array(_) => "an array".to_string(),
        Value::InlineTable(_) => "an inline table".to_string(),
    }
}

fn describe_item(item: &Item) -> String {
    match item {
        Item::None => "nothing".to_string(),
        Item::Value(v) => describe_value(v),
        Item::Table(_) => "a table".to_string(),
        Item::ArrayOfTables(_) => "an array of tables".to_string(),
    }
}

/// Why `name` does not match [`NAME_PATTERN`], if it does not.
fn name_problem(name: &str) -> Option<String> {
    let first = match name.chars().next() {
        None => return Some("it is empty".to_string()),
        Some(c) => c,
    };
    if !first.is_ascii_lowercase() {
        return Some(format!(
            "it must start with a lowercase letter a-z, not {first:?}"
        ));
    }
    if let Some(bad) = name
        .chars()
        .find(|c| !(c.is_ascii_lowercase() || c.is_ascii_digit() || *c == '_'))
    {
        return Some(format!(
            "it may contain only lowercase letters a-z, digits and `_`, not {bad:?}"
        ));
    }
    if name.len() > NAME_MAX_LEN {
        return Some(format!(
            "it is {} characters long, at most {NAME_MAX_LEN} are allowed",
            name.len()
        ));
    }
    None
}

/// Checks a design name; `Err` is the message tail after "`design.name` = "x" ".
pub(crate) fn check_name(name: &str) -> Result<(), String> {
    if let Some(p) = name_problem(name) {
        return Err(format!("is not a valid name: {p} (allowed {NAME_PATTERN})"));
    }
    if is_hdl_keyword(name) {
        return Err(
            "is a Verilog/SystemVerilog keyword and cannot prefix module names; choose another name"
                .to_string(),
        );
    }
    Ok(())
}

/// "`fast.threshold` = 300 is out of range (allowed 1..=255)"
pub(crate) fn int_out_of_range(f: &IntField, v: i64) -> String {
    format!(
        "`{}` = {v} is out of range (allowed {})",
        f.path(),
        f.allowed()
    )
}

/// The values that the cross-field rules look at; `None` for a value that
/// was rejected (a rule needing it is then not checked).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct CrossValues {
    pub(crate) width: Option<u32>,
    pub(crate) height: Option<u32>,
    pub(crate) pixel_output: Option<bool>,
    pub(crate) tessellation_enabled: Option<bool>,
    pub(crate) tile_width: Option<u32>,
    pub(crate) tile_height: Option<u32>,
}

impl CrossValues {
    pub(crate) fn of(c: &HardwareConfig) -> Self {
        CrossValues {
            width: Some(c.image.width),
            height: Some(c.image.height),
            pixel_output: Some(c.fast.pixel_output),
            tessellation_enabled: Some(c.tessellation.enabled),
            tile_width: Some(c.tessellation.tile_width),
            tile_height: Some(c.tessellation.tile_height),
        }
    }
}

/// A violated cross-field rule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct CrossError {
    /// The fields to point at, best first (a diagnostic is placed at the
    /// first one written in the file, else at its table header).
    pub(crate) blame: &'static [&'static str],
    /// Every field the rule involves, for labelling overrides.
    pub(crate) involves: &'static [&'static str],
    /// The message (it names the fields and the limit).
    pub(crate) message: String,
}

/// The message of the "no output" rule.
pub(crate) const NO_OUTPUT: &str =
    "the design would have no output: set fast.pixel_output = true or tessellation.enabled = true";

/// Checks the rules between fields (`schema` module docs): the tile grid
/// limits, when tessellation is enabled and the sizes are valid, and that
/// the design has an output.
pub(crate) fn cross_field_errors(v: &CrossValues) -> Vec<CrossError> {
    let mut out = Vec::new();
    let ceil_div = |a: u32, b: u32| u64::from(a).div_ceil(u64::from(b.max(1)));
    if v.tessellation_enabled == Some(true) {
        if let (Some(w), Some(tw)) = (v.width, v.tile_width) {
            let cols = ceil_div(w, tw);
            if cols > MAX_TILE_COLUMNS {
                out.push(CrossError {
                    blame: &["tessellation.tile_width", "image.width"],
                    involves: &["image.width", "tessellation.tile_width"],
                    message: format!(
                        "too many tile columns: ceil(`image.width` / `tessellation.tile_width`) \
                         = ceil({w} / {tw}) = {cols}, at most {MAX_TILE_COLUMNS} are allowed"
                    ),
                });
            }
            if let (Some(h), Some(th)) = (v.height, v.tile_height) {
                let rows = ceil_div(h, th);
                let tiles = cols * rows;
                if tiles > MAX_TILES {
                    out.push(CrossError {
                        blame: &[
                            "tessellation.tile_height",
                            "tessellation.tile_width",
                            "image.height",
                        ],
                        involves: &[
                            "image.width",
                            "image.height",
                            "tessellation.tile_width",
                            "tessellation.tile_height",
                        ],
                        message: format!(
                            "too many tiles: ceil(`image.width` / `tessellation.tile_width`) \
                             * ceil(`image.height` / `tessellation.tile_height`) \
                             = ceil({w} / {tw}) * ceil({h} / {th}) = {cols} * {rows} = {tiles}, \
                             at most {MAX_TILES} are allowed"
                        ),
                    });
                }
            }
        }
    }
    if v.pixel_output == Some(false) && v.tessellation_enabled == Some(false) {
        out.push(CrossError {
            blame: &["tessellation.enabled", "fast.pixel_output"],
            involves: &["fast.pixel_output", "tessellation.enabled"],
            message: NO_OUTPUT.to_string(),
        });
    }
    out
}

impl<'a> Reader<'a> {
    pub(crate) fn new(path: &'a Path, text: &'a str) -> Self {
        Reader {
            path,
            lines: LineIndex::new(text),
            diags: Vec::new(),
        }
    }

    /// Records a diagnostic at `span` (its start), or without a position.
    pub(crate) fn error(
        &mut self,
        span: Option<Range<usize>>,
        kind: DiagnosticKind,
        field: impl Into<String>,
        message: impl Into<String>,
    ) {
        let field = field.into();
        self.diags.push(Diagnostic {
            path: self.path.to_path_buf(),
            location: span.map(|s| self.lines.location(s.start)),
            kind,
            field: if field.is_empty() { None } else { Some(field) },
            message: message.into(),
        });
    }

    pub(crate) fn has_errors(&self) -> bool {
        !self.diags.is_empty()
    }

    pub(crate) fn into_error(self) -> ConfigError {
        ConfigError::new(self.diags)
    }

    /// Reports every top-level key that is not a table of the schema.
    pub(crate) fn reject_unknown_tables(&mut self, root: &dyn TableLike) {
        let allowed: Vec<&str> = TABLES.iter().map(|t| t.name).collect();
        for (key, item) in root.iter() {
            if item.is_none() || allowed.contains(&key) {
                continue;
            }
            let span = root.key(key).and_then(|k| k.span()).or_else(|| item.span());
            let what = if item.is_table_like() {
                format!("table `[{key}]`")
            } else {
                format!("top-level field `{key}`")
            };
            self.error(
                span,
                DiagnosticKind::UnknownTable,
                key,
                format!(
                    "unknown {what}; expected one of the tables: {}",
                    allowed.join(", ")
                ),
            );
        }
    }

    /// The table `name` of `root`, checking that its keys are all fields of
    /// the schema. `required` adds a "missing table" error when it is absent.
    /// `None` when absent or not a table (the latter is reported).
    pub(crate) fn table<'d>(
        &mut self,
        root: &'d dyn TableLike,
        name: &'static str,
        required: bool,
    ) -> Option<TableRef<'d>> {
        let allowed: Vec<&'static str> = FIELDS
            .iter()
            .filter(|f| f.table() == name)
            .map(|f| f.key())
            .collect();
        let (key, item) = match root.get_key_value(name) {
            Some((k, i)) if !i.is_none() => (k, i),
            _ => {
                if required {
                    let needs: Vec<String> = FIELDS
                        .iter()
                        .filter(|f| f.table() == name && f.default_str() == "required")
                        .map(|f| format!("`{}`", f.key()))
                        .collect();
                    let needs = if needs.is_empty() {
                        String::new()
                    } else {
                        format!(" (with {})", needs.join(" and "))
                    };
                    self.error(
                        None,
                        DiagnosticKind::MissingTable,
                        name,
                        format!("missing required table `[{name}]`{needs}"),
                    );
                }
                return None;
            }
        };
        let table = match item.as_table_like() {
            Some(t) => t,
            None => {
                self.error(
                    item.span().or_else(|| key.span()),
                    DiagnosticKind::WrongType,
                    name,
                    format!(
                        "`{name}` must be a table (`[{name}]`), found {}",
                        describe_item(item)
                    ),
                );
                return None;
            }
        };
        let span = item.span().or_else(|| key.span());
        for (k, it) in table.iter() {
            if it.is_none() || allowed.contains(&k) {
                continue;
            }
            let kspan = table.key(k).and_then(|k| k.span()).or_else(|| it.span());
            self.error(
                kspan,
                DiagnosticKind::UnknownField,
                format!("{name}.{k}"),
                format!(
                    "unknown field `{name}.{k}`; expected one of: {}",
                    allowed.join(", ")
                ),
            );
        }
        Some(TableRef { name, table, span })
    }

    fn find<'d>(t: &TableRef<'d>, key: &str) -> Found<'d> {
        match t.table.get_key_value(key) {
            None => Found::Absent,
            Some((_, Item::None)) => Found::Absent,
            Some((k, Item::Value(v))) => Found::Value(v, v.span().or_else(|| k.span())),
            Some((k, item)) => Found::Other(item, item.span().or_else(|| k.span())),
        }
    }

    /// Reports a missing required field (when its table exists; a missing
    /// table was reported already).
    fn missing(&mut self, t: Option<&TableRef<'_>>, path: String, what: String) {
        if let Some(t) = t {
            let span = t.span.clone();
            self.error(
                span,
                DiagnosticKind::MissingField,
                path.clone(),
                format!(
                    "missing required field `{path}` ({what}) in table `[{}]`",
                    t.name
                ),
            );
        }
    }

    fn wrong_type(
        &mut self,
        span: Option<Range<usize>>,
        path: String,
        expected: String,
        found: String,
    ) {
        self.error(
            span,
            DiagnosticKind::WrongType,
            path.clone(),
            format!("field `{path}` must be {expected}, found {found}"),
        );
    }

    /// An integer field within its range. `None` after a diagnostic.
    pub(crate) fn int(&mut self, t: Option<&TableRef<'_>>, f: &IntField) -> Option<i64> {
        let found = match t {
            Some(t) => Self::find(t, f.key),
            None => Found::Absent,
        };
        let expected = || format!("an integer in {}", f.allowed());
        match found {
            Found::Absent => {
                if f.default.is_none() {
                    self.missing(t, f.path(), format!("integer, allowed {}", f.allowed()));
                }
                f.default
            }
            Found::Value(Value::Integer(i), span) => {
                let v = *i.value();
                if f.range.contains(&v) {
                    Some(v)
                } else {
                    self.error(
                        span,
                        DiagnosticKind::OutOfRange,
                        f.path(),
                        format!("field {}", int_out_of_range(f, v)),
                    );
                    None
                }
            }
            Found::Value(v, span) => {
                self.wrong_type(span, f.path(), expected(), describe_value(v));
                None
            }
            Found::Other(item, span) => {
                self.wrong_type(span, f.path(), expected(), describe_item(item));
                None
            }
        }
    }

    /// A boolean field. `None` after a diagnostic.
    pub(crate) fn bool(&mut self, t: Option<&TableRef<'_>>, f: &BoolField) -> Option<bool> {
        let found = match t {
            Some(t) => Self::find(t, f.key),
            None => Found::Absent,
        };
        let expected = || format!("a boolean ({})", f.allowed());
        match found {
            Found::Absent => {
                if f.default.is_none() {
                    self.missing(t, f.path(), format!("boolean, {}", f.allowed()));
                }
                f.default
            }
            Found::Value(Value::Boolean(b), _) => Some(*b.value()),
            Found::Value(v, span) => {
                self.wrong_type(span, f.path(), expected(), describe_value(v));
                None
            }
            Found::Other(item, span) => {
                self.wrong_type(span, f.path(), expected(), describe_item(item));
                None
            }
        }
    }

    /// Reports the violated cross-field rules. Each is placed at its first
    /// blamed field whose table is present: at the field when it is written,
    /// else at the table header; without a position when no such table is.
    fn cross_fields(&mut self, v: &CrossValues, tables: &[Option<&TableRef<'_>>]) {
        for e in cross_field_errors(v) {
            let table_of = |path: &'static str| {
                let (table, key) = path.split_once('.').unwrap_or((path, ""));
                let t = tables.iter().flatten().find(|t| t.name == table).copied();
                (t, key)
            };
            let at = e.blame.iter().find_map(|path| {
                let (t, key) = table_of(path);
                let t = t?;
                match Self::find(t, key) {
                    Found::Value(_, span) | Found::Other(_, span) => Some((*path, span)),
                    Found::Absent => Some((*path, t.span.clone())),
                }
            });
            let (field, span) = at.unwrap_or((e.blame.first().copied().unwrap_or(""), None));
            self.error(span, DiagnosticKind::Conflict, field, e.message);
        }
    }

    /// A float field (integers accepted) within its range.
    pub(crate) fn float(&mut self, t: Option<&TableRef<'_>>, f: &FloatField) -> Option<f64> {
        let found = match t {
            Some(t) => Self::find(t, f.key),
            None => Found::Absent,
        };
        let expected = || format!("a number in {}", f.allowed());
        let (v, span) = match found {
            Found::Absent => {
                if f.default.is_none() {
                    self.missing(t, f.path(), format!("float, allowed {}", f.allowed()));
                }
                return f.default;
            }
            Found::Value(Value::Float(x), span) => (*x.value(), span),
            Found::Value(Value::Integer(i), span) => (*i.value() as f64, span),
            Found::Value(v, span) => {
                self.wrong_type(span, f.path(), expected(), describe_value(v));
                return None;
            }
            Found::Other(item, span) => {
                self.wrong_type(span, f.path(), expected(), describe_item(item));
                return None;
            }
        };
        if f.range.contains(&v) {
            Some(v)
        } else {
            self.error(
                span,
                DiagnosticKind::OutOfRange,
                f.path(),
                format!(
                    "field `{}` = {} is out of range (allowed {})",
                    f.path(),
                    fmt_float(v),
                    f.allowed()
                ),
            );
            None
        }
    }

    /// A string field; `None` after a diagnostic or when absent.
    fn string<'d>(
        &mut self,
        t: Option<&TableRef<'d>>,
        table: &str,
        key: &str,
        expected: &str,
    ) -> Result<Option<StrAt<'d>>, ()> {
        let path = format!("{table}.{key}");
        let found = match t {
            Some(t) => Self::find(t, key),
            None => Found::Absent,
        };
        match found {
            Found::Absent => Ok(None),
            Found::Value(Value::String(s), span) => Ok(Some((s.value().as_str(), span))),
            Found::Value(v, span) => {
                self.wrong_type(span, path, expected.to_string(), describe_value(v));
                Err(())
            }
            Found::Other(item, span) => {
                self.wrong_type(span, path, expected.to_string(), describe_item(item));
                Err(())
            }
        }
    }

    /// A required design-name field.
    pub(crate) fn name(&mut self, t: Option<&TableRef<'_>>, f: &NameField) -> Option<String> {
        let expected = format!("a string matching {NAME_PATTERN}");
        match self.string(t, f.table, f.key, &expected) {
            Err(()) => None,
            Ok(None) => {
                self.missing(t, f.path(), format!("string matching {NAME_PATTERN}"));
                None
            }
            Ok(Some((s, span))) => match check_name(s) {
                Ok(()) => Some(s.to_string()),
                Err(why) => {
                    self.error(
                        span,
                        DiagnosticKind::InvalidValue,
                        f.path(),
                        format!("field `{}` = {} {why}", f.path(), truncate(s)),
                    );
                    None
                }
            },
        }
    }

    /// A choice field; gives the chosen option.
    pub(crate) fn choice(
        &mut self,
        t: Option<&TableRef<'_>>,
        f: &ChoiceField,
    ) -> Option<&'static str> {
        let expected = format!("a string, one of: {}", f.allowed());
        match self.string(t, f.table, f.key, &expected) {
            Err(()) => None,
            Ok(None) => {
                if f.default.is_none() {
                    self.missing(t, f.path(), format!("string, one of: {}", f.allowed()));
                }
                f.default
            }
            Ok(Some((s, span))) => match f.options.iter().find(|o| **o == s) {
                Some(o) => Some(*o),
                None => {
                    self.error(
                        span,
                        DiagnosticKind::InvalidValue,
                        f.path(),
                        format!(
                            "field `{}` = {} is not allowed (allowed one of: {})",
                            f.path(),
                            truncate(s),
                            f.allowed()
                        ),
                    );
                    None
                }
            },
        }
    }

    /// Reports a core's own table used with another core.
    fn reject_foreign_core_tables(&mut self, root: &dyn TableLike, core: Option<CoreKind>) {
        let Some(core) = core else { return };
        for other in CoreKind::ALL.iter().copied().filter(|c| *c != core) {
            for &name in other.tables() {
                if core.tables().contains(&name) {
                    continue;
                }
                if let Some((k, item)) = root.get_key_value(name) {
                    if item.is_none() {
                        continue;
                    }
                    self.error(
                        k.span().or_else(|| item.span()),
                        DiagnosticKind::UnknownTable,
                        name,
                        format!(
                            "table `[{name}]` applies only to design.core = \"{other}\", but design.core = \"{core}\""
                        ),
                    );
                }
            }
        }
    }
}

/// Validates `text` (the UTF-8 content of `path`, whose raw bytes are `bytes`).
pub(crate) fn validate(path: &Path, text: &str, bytes: &[u8]) -> Result<ConfigFile, ConfigError> {
    validate_with(path, text, bytes, false)
}

/// [`validate`]; with `image_from_run` the rules between `[image]` and the
/// tile grid are not checked, because the run replaces the image size (the
/// caller checks them against the size it uses).
pub(crate) fn validate_with(path: &Path, text: &str, bytes: &[u8], image_from_run: bool) -> Result<ConfigFile, ConfigError> {
    let doc = match ImDocument::parse(text) {
        Ok(d) => d,
        Err(e) => {
            let mut r = Reader::new(path, text);
            let msg = e
                .message()
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect::<Vec<_>>()
                .join("; ");
            r.error(
                e.span(),
                DiagnosticKind::Syntax,
                "",
                format!("TOML syntax error: {msg}"),
            );
            return Err(r.into_error());
        }
    };
    let root: &dyn TableLike = doc.as_table();

    let present = |name: &str| root.get(name).is_some_and(|i| !i.is_none());
    if !present("design") {
        for kind in crate::NON_HARDWARE_TABLES {
            if root.get(kind).is_some_and(|i| i.is_table_like()) {
                return Ok(ConfigFile::NonHardware {
                    path: path.to_path_buf(),
                    kind,
                });
            }
        }
        let what = if root.is_empty() {
            "the file is empty (no tables or fields)"
        } else {
            "not a hardware config"
        };
        return Err(ConfigError::single(
            path,
            DiagnosticKind::NotHardware,
            None,
            format!("{what}: {HARDWARE_NEEDS}"),
        ));
    }

    let mut r = Reader::new(path, text);
    r.reject_unknown_tables(root);

    // [design]
    let design = r.table(root, "design", true);
    let name = r.name(design.as_ref(), &DESIGN_NAME);
    let core = r
        .choice(design.as_ref(), &DESIGN_CORE)
        .and_then(CoreKind::from_name);
    let clock_mhz = r.float(design.as_ref(), &DESIGN_CLOCK_MHZ);
    r.reject_foreign_core_tables(root, core);

    // [image]
    let image = r.table(root, "image", core.map_or(true, CoreKind::needs_image));
    let width = r.int(image.as_ref(), &IMAGE_WIDTH);
    let height = r.int(image.as_ref(), &IMAGE_HEIGHT);

    // [fast]
    let fast = r.table(root, "fast", false);
    let arc_length = r.int(fast.as_ref(), &FAST_ARC_LENGTH);
    let threshold = r.int(fast.as_ref(), &FAST_THRESHOLD);
    let pixel_output = r.bool(fast.as_ref(), &FAST_PIXEL_OUTPUT);

    // [tessellation]
    let tessellation = r.table(root, "tessellation", false);
    let tess_enabled = r.bool(tessellation.as_ref(), &TESSELLATION_ENABLED);
    let tile_width = r.int(tessellation.as_ref(), &TESSELLATION_TILE_WIDTH);
    let tile_height = r.int(tessellation.as_ref(), &TESSELLATION_TILE_HEIGHT);

    // Rules between fields, on the values that passed their own checks.
    let u32_of = |v: Option<i64>| v.and_then(|v| u32::try_from(v).ok());
    let cross = CrossValues {
        width: if image_from_run { None } else { u32_of(width) },
        height: if image_from_run { None } else { u32_of(height) },
        pixel_output,
        tessellation_enabled: tess_enabled,
        tile_width: u32_of(tile_width),
        tile_height: u32_of(tile_height),
    };
    r.cross_fields(
        &cross,
        &[image.as_ref(), fast.as_ref(), tessellation.as_ref()],
    );

    if r.has_errors() {
        return Err(r.into_error());
    }
    let build = || -> Option<HardwareConfig> {
        Some(HardwareConfig {
            path: path.to_path_buf(),
            name: name?,
            core: core?,
            clock_mhz: clock_mhz?,
            image: ImageConfig {
                width: u32::try_from(width?).ok()?,
                height: u32::try_from(height?).ok()?,
            },
            fast: FastConfig {
                arc_length: u32::try_from(arc_length?).ok()?,
                threshold: u8::try_from(threshold?).ok()?,
                pixel_output: pixel_output?,
            },
            tessellation: TessellationConfig {
                enabled: tess_enabled?,
                tile_width: u32::try_from(tile_width?).ok()?,
                tile_height: u32::try_from(tile_height?).ok()?,
            },
            source_hash: crate::sha256_hex(bytes),
        })
    };
    match build() {
        Some(cfg) => Ok(ConfigFile::Hardware(cfg)),
        // Unreachable when every read reports its failures; never panic.
        None => Err(ConfigError::single(
            path,
            DiagnosticKind::InvalidValue,
            None,
            "internal error: a field was rejected without a message",
        )),
    }
}
