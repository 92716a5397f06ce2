//! The EMVS reconstruction config: the `[emvs]` table of
//! `configs/eventor_davis.toml`.
//!
//! ```toml
//! [emvs]
//! dim_x = 240                    # DSI width  (virtual-camera pixels)
//! dim_y = 180                    # DSI height (virtual-camera pixels)
//! dim_z = 100                    # depth planes, at most 256
//! min_depth = 0.5                # metres
//! max_depth = 5.0                # metres
//! spacing = "inverse"            # "inverse" | "linear"
//! voting = "bilinear"            # "bilinear" | "nearest"
//! packet_size = 1024             # events per packet
//! pose_index = 512               # the packet's pose is taken at this event
//! reference = "middle"           # "middle" | "keyviews"
//! keyview_distance = 0.3         # metres between key views (reference = "keyviews")
//! adaptive_threshold_kernel = 5  # 3, 5 or 7
//! adaptive_threshold_c = 5       # mask = c8 - G(c8) > C
//! median = 5                     # odd median window, 1 = none
//! border = 2                     # pixels with x <= b or x >= dim_x - b are cleared
//! outlier_radius = 0.05          # metres
//! outlier_neighbours = 3         # neighbours within the radius needed to keep a point
//! sensor_width = 240             # sensor size when the calibration file has none
//! sensor_height = 180
//! # time_start = 0.0             # optional time window (seconds) of the events used
//! # time_end = 2.0
//! ```
//!
//! Every field is optional; an absent field takes the default above
//! ([`EmvsConfig::default`]). The file has no `[design]` table (it describes
//! no hardware). Unknown tables and fields are refused. All problems of a
//! file are reported at once, one per line, in file order, as
//! `PATH:LINE:COL: message` (columns count characters), e.g.
//!
//! ```text
//! configs/eventor_davis.toml:5:9: field `emvs.dim_z` = 300 is out of range (allowed 1..=256)
//! configs/eventor_davis.toml:9:1: unknown field `emvs.votng`; expected one of: dim_x, ...
//! ```

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use serde::Serialize;
use toml_edit::{ImDocument, Item, Value};

/// How the depth planes are spaced between `min_depth` and `max_depth`
/// (see [`crate::geometry::depth_planes`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Spacing {
    /// Evenly spaced in inverse depth (the reference default); plane 0 is at `max_depth`.
    Inverse,
    /// Evenly spaced in depth; plane 0 is at `min_depth`.
    Linear,
}

/// How a back-projected event votes in a depth plane (see [`crate::dsi`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Voting {
    /// Four voxels, bilinear weights (the EMVS reference).
    Bilinear,
    /// One voxel, +1 (Eventor).
    Nearest,
}

impl Voting {
    /// `"bilinear"` or `"nearest"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Voting::Bilinear => "bilinear",
            Voting::Nearest => "nearest",
        }
    }
}

impl fmt::Display for Voting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How the reference view(s) of the DSI are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Reference {
    /// One reference view: the pose at the middle of the trajectory's time span.
    Middle,
    /// Key views chosen by distance along the trajectory (EMVS paper, Sec. 5.1):
    /// a new key view starts when the camera is more than `keyview_distance`
    /// metres from the current one. See [`crate::reconstruct::keyview_segments`].
    Keyviews,
}

/// The `[emvs]` table. Field docs give the default and the allowed range.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EmvsConfig {
    /// DSI width in virtual-camera pixels; default 240, allowed 3..=2048.
    pub dim_x: u32,
    /// DSI height in virtual-camera pixels; default 180, allowed 3..=2048.
    pub dim_y: u32,
    /// Number of depth planes; default 100, allowed 1..=256 (the depth index is 8-bit).
    pub dim_z: u32,
    /// Nearest depth bound in metres; default 0.5, allowed 0.01..=1000.
    pub min_depth: f64,
    /// Farthest depth bound in metres; default 5.0, allowed 0.01..=1000, > `min_depth`.
    pub max_depth: f64,
    /// Plane spacing; default inverse.
    pub spacing: Spacing,
    /// Voting; default bilinear (the CLI's `--voting` overrides it).
    pub voting: Voting,
    /// Events per packet; default 1024, allowed 1..=1048576.
    pub packet_size: usize,
    /// Index in the packet of the event whose timestamp gives the packet's
    /// pose; default 512, allowed 0..packet_size.
    pub pose_index: usize,
    /// Reference-view selection; default middle.
    pub reference: Reference,
    /// Distance in metres between key views (`reference = "keyviews"`);
    /// default 0.3, allowed 0.001..=1000.
    pub keyview_distance: f64,
    /// Adaptive-threshold Gaussian kernel size; default 5, allowed 3, 5, 7.
    pub adaptive_threshold_kernel: u32,
    /// Adaptive-threshold offset C (mask = c8 - G(c8) > C); default 5, allowed -255..=255.
    pub adaptive_threshold_c: i32,
    /// Median window size (odd; 1 = no filtering); default 5, allowed 1..=15.
    pub median: u32,
    /// Border cleared from the mask; default 2, allowed 0..=64.
    pub border: u32,
    /// Radius of the outlier removal in metres; default 0.05, allowed 0.0001..=100.
    pub outlier_radius: f64,
    /// Neighbours needed within the radius to keep a point (0 = keep all);
    /// default 3, allowed 0..=10000.
    pub outlier_neighbours: u32,
    /// Sensor width used when the calibration file gives no size; default 240.
    pub sensor_width: u32,
    /// Sensor height used when the calibration file gives no size; default 180.
    pub sensor_height: u32,
    /// Optional start of the time window of events used (seconds).
    pub time_start: Option<f64>,
    /// Optional end of the time window of events used (seconds).
    pub time_end: Option<f64>,
}

impl Default for EmvsConfig {
    fn default() -> Self {
        EmvsConfig {
            dim_x: 240,
            dim_y: 180,
            dim_z: 100,
            min_depth: 0.5,
            max_depth: 5.0,
            spacing: Spacing::Inverse,
            voting: Voting::Bilinear,
            packet_size: 1024,
            pose_index: 512,
            reference: Reference::Middle,
            keyview_distance: 0.3,
            adaptive_threshold_kernel: 5,
            adaptive_threshold_c: 5,
            median: 5,
            border: 2,
            outlier_radius: 0.05,
            outlier_neighbours: 3,
            sensor_width: 240,
            sensor_height: 180,
            time_start: None,
            time_end: None,
        }
    }
}

/// The fields of `[emvs]`, in schema order (for "expected one of").
pub const FIELDS: &[&str] = &[
    "dim_x",
    "dim_y",
    "dim_z",
    "min_depth",
    "max_depth",
    "spacing",
    "voting",
    "packet_size",
    "pose_index",
    "reference",
    "keyview_distance",
    "adaptive_threshold_kernel",
    "adaptive_threshold_c",
    "median",
    "border",
    "outlier_radius",
    "outlier_neighbours",
    "sensor_width",
    "sensor_height",
    "time_start",
    "time_end",
];

/// One problem in a config file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigDiagnostic {
    /// The file, as given.
    pub path: PathBuf,
    /// 1-based line and column (characters), if the problem has a position.
    pub location: Option<(usize, usize)>,
    /// The message, without the `PATH:LINE:COL: ` prefix.
    pub message: String,
    offset: usize,
}

impl fmt::Display for ConfigDiagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.location {
            Some((l, c)) => write!(f, "{}:{l}:{c}: {}", self.path.display(), self.message),
            None => write!(f, "{}: {}", self.path.display(), self.message),
        }
    }
}

/// Every problem of a config file (never empty), one per line, in file order.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", .diagnostics.iter().map(|d| d.to_string()).collect::<Vec<_>>().join("\n"))]
pub struct EmvsConfigError {
    /// The diagnostics, in file order (those without a position last).
    pub diagnostics: Vec<ConfigDiagnostic>,
}

struct Reader<'a> {
    path: &'a Path,
    text: &'a str,
    diags: Vec<ConfigDiagnostic>,
}

fn fmt_float(v: f64) -> String {
    if v.is_nan() {
        "NaN".into()
    } else if v.is_infinite() {
        if v > 0.0 { "inf".into() } else { "-inf".into() }
    } else if v == v.trunc() && v.abs() < 1e15 {
        format!("{v:.1}")
    } else {
        format!("{v}")
    }
}

fn describe(item: &Item) -> String {
    match item {
        Item::None => "nothing".into(),
        Item::Value(Value::String(s)) => format!("string {:?}", s.value()),
        Item::Value(Value::Integer(i)) => format!("integer {}", i.value()),
        Item::Value(Value::Float(f)) => format!("float {}", fmt_float(*f.value())),
        Item::Value(Value::Boolean(b)) => format!("boolean {}", b.value()),
        Item::Value(Value::Datetime(d)) => format!("datetime {}", d.value()),
        Item::Value(Value::Array(_)) => "an array".into(),
        Item::Value(Value::InlineTable(_)) => "an inline table".into(),
        Item::Table(_) => "a table".into(),
        Item::ArrayOfTables(_) => "an array of tables".into(),
    }
}

impl<'a> Reader<'a> {
    fn error(&mut self, span: Option<Range<usize>>, message: String) {
        let (location, offset) = match span {
            Some(s) => {
                let mut off = s.start.min(self.text.len());
                while !self.text.is_char_boundary(off) {
                    off -= 1;
                }
                let before = &self.text[..off];
                let line = before.matches('\n').count() + 1;
                let start = before.rfind('\n').map_or(0, |i| i + 1);
                let mut col = self.text[start..off].chars().count() + 1;
                if start == 0 && off > 0 && self.text.starts_with('\u{feff}') {
                    col -= 1;
                }
                (Some((line, col)), off)
            }
            None => (None, usize::MAX),
        };
        self.diags.push(ConfigDiagnostic {
            path: self.path.to_path_buf(),
            location,
            message,
            offset,
        });
    }
}

fn span_of(t: &dyn toml_edit::TableLike, key: &str, item: &Item) -> Option<Range<usize>> {
    item.span().or_else(|| t.key(key).and_then(|k| k.span()))
}

/// Reads an integer field within `range`.
fn int_field(
    r: &mut Reader,
    t: &dyn toml_edit::TableLike,
    key: &str,
    range: std::ops::RangeInclusive<i64>,
) -> Option<i64> {
    let item = t.get(key)?;
    let span = span_of(t, key, item);
    match item {
        Item::Value(Value::Integer(i)) => {
            let v = *i.value();
            if range.contains(&v) {
                Some(v)
            } else {
                r.error(
                    span,
                    format!(
                        "field `emvs.{key}` = {v} is out of range (allowed {}..={})",
                        range.start(),
                        range.end()
                    ),
                );
                None
            }
        }
        other => {
            r.error(
                span,
                format!(
                    "field `emvs.{key}` must be an integer in {}..={}, found {}",
                    range.start(),
                    range.end(),
                    describe(other)
                ),
            );
            None
        }
    }
}

/// Reads a float field (integers accepted) within `range`.
fn float_field(
    r: &mut Reader,
    t: &dyn toml_edit::TableLike,
    key: &str,
    range: std::ops::RangeInclusive<f64>,
) -> Option<f64> {
    let item = t.get(key)?;
    let span = span_of(t, key, item);
    let allowed = format!("{}..={}", fmt_float(*range.start()), fmt_float(*range.end()));
    let v = match item {
        Item::Value(Value::Float(f)) => *f.value(),
        Item::Value(Value::Integer(i)) => *i.value() as f64,
        other => {
            r.error(
                span,
                format!("field `emvs.{key}` must be a number in {allowed}, found {}", describe(other)),
            );
            return None;
        }
    };
    if range.contains(&v) {
        Some(v)
    } else {
        r.error(
            span,
            format!("field `emvs.{key}` = {} is out of range (allowed {allowed})", fmt_float(v)),
        );
        None
    }
}

/// Reads a string field that must be one of `choices`.
fn choice_field<'c>(
    r: &mut Reader,
    t: &dyn toml_edit::TableLike,
    key: &str,
    choices: &[&'c str],
) -> Option<&'c str> {
    let item = t.get(key)?;
    let span = span_of(t, key, item);
    let list = choices.iter().map(|c| format!("\"{c}\"")).collect::<Vec<_>>().join(", ");
    match item {
        Item::Value(Value::String(s)) => {
            let v = s.value().as_str();
            match choices.iter().find(|c| **c == v) {
                Some(c) => Some(c),
                None => {
                    r.error(span, format!("field `emvs.{key}` = {v:?} is not allowed (allowed {list})"));
                    None
                }
            }
        }
        other => {
            r.error(
                span,
                format!("field `emvs.{key}` must be one of the strings {list}, found {}", describe(other)),
            );
            None
        }
    }
}

impl EmvsConfig {
    /// Reads and validates a config file.
    pub fn from_file(path: &Path) -> Result<EmvsConfig, EmvsConfigError> {
        match std::fs::read(path) {
            Err(e) => Err(EmvsConfigError {
                diagnostics: vec![ConfigDiagnostic {
                    path: path.to_path_buf(),
                    location: None,
                    message: format!("cannot read config file: {e}"),
                    offset: usize::MAX,
                }],
            }),
            Ok(bytes) => match String::from_utf8(bytes) {
                Ok(text) => EmvsConfig::parse_str(path, &text),
                Err(e) => Err(EmvsConfigError {
                    diagnostics: vec![ConfigDiagnostic {
                        path: path.to_path_buf(),
                        location: None,
                        message: format!(
                            "the file is not valid UTF-8 text (first invalid byte at offset {})",
                            e.utf8_error().valid_up_to()
                        ),
                        offset: usize::MAX,
                    }],
                }),
            },
        }
    }

    /// Validates config text; `path` is used in the messages only.
    pub fn parse_str(path: &Path, text: &str) -> Result<EmvsConfig, EmvsConfigError> {
        let mut r = Reader { path, text, diags: Vec::new() };
        let doc = match ImDocument::parse(text) {
            Ok(d) => d,
            Err(e) => {
                let msg = e
                    .message()
                    .lines()
                    .map(str::trim)
                    .filter(|l| !l.is_empty())
                    .collect::<Vec<_>>()
                    .join("; ");
                r.error(e.span(), format!("TOML syntax error: {msg}"));
                return Err(EmvsConfigError { diagnostics: r.diags });
            }
        };
        let root = doc.as_table();
        let mut cfg = EmvsConfig::default();
        for (key, item) in root.iter() {
            if key == "emvs" || item.is_none() {
                continue;
            }
            let span = root.key(key).and_then(|k| k.span()).or_else(|| item.span());
            let what = if item.is_table_like() {
                format!("table `[{key}]`")
            } else {
                format!("top-level field `{key}`")
            };
            let extra = if key == "design" {
                " (an EMVS config describes no hardware and has no `[design]` table)"
            } else {
                ""
            };
            r.error(span, format!("unknown {what}; expected only the table `[emvs]`{extra}"));
        }
        let table = match root.get("emvs") {
            None => {
                r.error(None, "missing table `[emvs]`".into());
                None
            }
            Some(item) => match item.as_table_like() {
                Some(t) => Some(t),
                None => {
                    let span = item.span().or_else(|| root.key("emvs").and_then(|k| k.span()));
                    r.error(span, format!("`emvs` must be a table (`[emvs]`), found {}", describe(item)));
                    None
                }
            },
        };
        if let Some(t) = table {
            for (k, it) in t.iter() {
                if it.is_none() || FIELDS.contains(&k) {
                    continue;
                }
                let span = t.key(k).and_then(|k| k.span()).or_else(|| it.span());
                r.error(
                    span,
                    format!("unknown field `emvs.{k}`; expected one of: {}", FIELDS.join(", ")),
                );
            }
            let r = &mut r;
            macro_rules! int {
                ($f:ident, $range:expr) => {
                    if let Some(v) = int_field(r, t, stringify!($f), $range) {
                        cfg.$f = v as _;
                    }
                };
            }
            macro_rules! float {
                ($f:ident, $range:expr) => {
                    if let Some(v) = float_field(r, t, stringify!($f), $range) {
                        cfg.$f = v as _;
                    }
                };
            }
            int!(dim_x, 3..=2048);
            int!(dim_y, 3..=2048);
            int!(dim_z, 1..=256);
            float!(min_depth, 0.01..=1000.0);
            float!(max_depth, 0.01..=1000.0);
            if let Some(s) = choice_field(r, t, "spacing", &["inverse", "linear"]) {
                cfg.spacing = if s == "inverse" { Spacing::Inverse } else { Spacing::Linear };
            }
            if let Some(s) = choice_field(r, t, "voting", &["bilinear", "nearest"]) {
                cfg.voting = if s == "bilinear" { Voting::Bilinear } else { Voting::Nearest };
            }
            int!(packet_size, 1..=1 << 20);
            int!(pose_index, 0..=(1 << 20) - 1);
            if let Some(s) = choice_field(r, t, "reference", &["middle", "keyviews"]) {
                cfg.reference = if s == "middle" { Reference::Middle } else { Reference::Keyviews };
            }
            float!(keyview_distance, 0.001..=1000.0);
            if let Some(v) = int_field(r, t, "adaptive_threshold_kernel", 3..=7) {
                if v % 2 == 1 {
                    cfg.adaptive_threshold_kernel = v as u32;
                } else {
                    let span = t.get("adaptive_threshold_kernel").and_then(|i| span_of(t, "adaptive_threshold_kernel", i));
                    r.error(span, format!("field `emvs.adaptive_threshold_kernel` = {v} is not allowed (allowed 3, 5 or 7)"));
                }
            }
            int!(adaptive_threshold_c, -255..=255);
            if let Some(v) = int_field(r, t, "median", 1..=15) {
                if v % 2 == 1 {
                    cfg.median = v as u32;
                } else {
                    let span = t.get("median").and_then(|i| span_of(t, "median", i));
                    r.error(span, format!("field `emvs.median` = {v} is not allowed (allowed an odd number in 1..=15)"));
                }
            }
            int!(border, 0..=64);
            float!(outlier_radius, 0.0001..=100.0);
            int!(outlier_neighbours, 0..=10000);
            int!(sensor_width, 1..=4096);
            int!(sensor_height, 1..=4096);
            if let Some(v) = float_field(r, t, "time_start", -1e12..=1e12) {
                cfg.time_start = Some(v);
            }
            if let Some(v) = float_field(r, t, "time_end", -1e12..=1e12) {
                cfg.time_end = Some(v);
            }
            // Cross-field rules, reported at the second field.
            let at = |k: &str| t.get(k).and_then(|i| span_of(t, k, i));
            if r.diags.iter().all(|d| !d.message.contains("_depth`")) && cfg.max_depth <= cfg.min_depth {
                r.error(
                    at("max_depth").or_else(|| at("min_depth")),
                    format!(
                        "field `emvs.max_depth` = {} must be greater than `emvs.min_depth` = {}",
                        fmt_float(cfg.max_depth),
                        fmt_float(cfg.min_depth)
                    ),
                );
            }
            if cfg.pose_index >= cfg.packet_size {
                r.error(
                    at("pose_index").or_else(|| at("packet_size")),
                    format!(
                        "field `emvs.pose_index` = {} is out of range (allowed 0..={}, below `emvs.packet_size` = {})",
                        cfg.pose_index,
                        cfg.packet_size - 1,
                        cfg.packet_size
                    ),
                );
            }
            if let (Some(a), Some(b)) = (cfg.time_start, cfg.time_end) {
                if b <= a {
                    r.error(
                        at("time_end"),
                        format!(
                            "field `emvs.time_end` = {} must be greater than `emvs.time_start` = {}",
                            fmt_float(b),
                            fmt_float(a)
                        ),
                    );
                }
            }
        }
        if r.diags.is_empty() {
            Ok(cfg)
        } else {
            let mut diagnostics = r.diags;
            diagnostics.sort_by_key(|d| d.offset);
            Err(EmvsConfigError { diagnostics })
        }
    }

    /// Checks the invariants that [`EmvsConfig::parse_str`] enforces, for a
    /// config built in code (e.g. with a CLI override). `Err` names the field.
    pub fn check(&self) -> Result<(), String> {
        let bad = |f: &str, v: String, allowed: &str| {
            Err(format!("`emvs.{f}` = {v} is out of range (allowed {allowed})"))
        };
        if !(3..=2048).contains(&self.dim_x) {
            return bad("dim_x", self.dim_x.to_string(), "3..=2048");
        }
        if !(3..=2048).contains(&self.dim_y) {
            return bad("dim_y", self.dim_y.to_string(), "3..=2048");
        }
        if !(1..=256).contains(&self.dim_z) {
            return bad("dim_z", self.dim_z.to_string(), "1..=256");
        }
        if !(self.min_depth >= 0.01 && self.max_depth <= 1000.0 && self.max_depth > self.min_depth) {
            return Err(format!(
                "`emvs.min_depth` = {} and `emvs.max_depth` = {} must satisfy 0.01 <= min < max <= 1000",
                fmt_float(self.min_depth),
                fmt_float(self.max_depth)
            ));
        }
        if self.packet_size == 0 || self.pose_index >= self.packet_size {
            return bad("pose_index", self.pose_index.to_string(), "0..packet_size");
        }
        if ![3, 5, 7].contains(&self.adaptive_threshold_kernel) {
            return bad("adaptive_threshold_kernel", self.adaptive_threshold_kernel.to_string(), "3, 5 or 7");
        }
        if self.median % 2 == 0 || self.median > 15 {
            return bad("median", self.median.to_string(), "an odd number in 1..=15");
        }
        if !(self.outlier_radius > 0.0 && self.outlier_radius.is_finite()) {
            return bad("outlier_radius", fmt_float(self.outlier_radius), "0.0001..=100.0");
        }
        if !(self.keyview_distance > 0.0 && self.keyview_distance.is_finite()) {
            return bad("keyview_distance", fmt_float(self.keyview_distance), "0.001..=1000.0");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<EmvsConfig, String> {
        EmvsConfig::parse_str(Path::new("configs/eventor_davis.toml"), text).map_err(|e| e.to_string())
    }

    #[test]
    fn empty_table_is_the_default() {
        assert_eq!(parse("[emvs]\n").unwrap(), EmvsConfig::default());
        assert!(EmvsConfig::default().check().is_ok());
    }

    #[test]
    fn fields_are_read() {
        let c = parse(
            "[emvs]\ndim_z = 50\nmin_depth = 1\nmax_depth = 3.5\nspacing = \"linear\"\nvoting = \"nearest\"\n\
             reference = \"keyviews\"\nadaptive_threshold_c = -3\ntime_start = 0.5\ntime_end = 1\n",
        )
        .unwrap();
        assert_eq!(c.dim_z, 50);
        assert_eq!((c.min_depth, c.max_depth), (1.0, 3.5));
        assert_eq!(c.spacing, Spacing::Linear);
        assert_eq!(c.voting, Voting::Nearest);
        assert_eq!(c.reference, Reference::Keyviews);
        assert_eq!(c.adaptive_threshold_c, -3);
        assert_eq!((c.time_start, c.time_end), (Some(0.5), Some(1.0)));
    }

    #[test]
    fn errors_name_file_line_column_field_and_range() {
        assert_eq!(
            parse("[emvs]\ndim_x = 240\ndim_z = 300\n").unwrap_err(),
            "configs/eventor_davis.toml:3:9: field `emvs.dim_z` = 300 is out of range (allowed 1..=256)"
        );
        let e = parse("[emvs]\nvotng = \"nearest\"\nvoting = \"best\"\nmedian = 4\nmin_depth = \"x\"\n").unwrap_err();
        let lines: Vec<&str> = e.lines().collect();
        assert_eq!(lines.len(), 4, "{e}");
        assert!(lines[0].starts_with("configs/eventor_davis.toml:2:1: unknown field `emvs.votng`; expected one of: dim_x, dim_y"), "{e}");
        assert_eq!(lines[1], "configs/eventor_davis.toml:3:10: field `emvs.voting` = \"best\" is not allowed (allowed \"bilinear\", \"nearest\")");
        assert_eq!(lines[2], "configs/eventor_davis.toml:4:10: field `emvs.median` = 4 is not allowed (allowed an odd number in 1..=15)");
        assert_eq!(lines[3], "configs/eventor_davis.toml:5:13: field `emvs.min_depth` must be a number in 0.01..=1000.0, found string \"x\"");
    }

    #[test]
    fn cross_field_rules_and_tables() {
        assert_eq!(
            parse("[emvs]\nmin_depth = 2.0\nmax_depth = 1.0\n").unwrap_err(),
            "configs/eventor_davis.toml:3:13: field `emvs.max_depth` = 1.0 must be greater than `emvs.min_depth` = 2.0"
        );
        assert_eq!(
            parse("[emvs]\npacket_size = 64\n").unwrap_err(),
            "configs/eventor_davis.toml:2:15: field `emvs.pose_index` = 512 is out of range (allowed 0..=63, below `emvs.packet_size` = 64)"
        );
        let e = parse("[design]\nname = \"x\"\n[emvs]\n").unwrap_err();
        assert!(e.starts_with("configs/eventor_davis.toml:1:2: unknown table `[design]`"), "{e}");
        assert_eq!(parse("x = 1\n").unwrap_err().lines().count(), 2);
        assert!(parse("[emvs\n").unwrap_err().starts_with("configs/eventor_davis.toml:1:"));
        assert!(parse("emvs = 3\n").unwrap_err().contains("`emvs` must be a table"));
        assert!(parse("[emvs]\ndim_x = 1.5\n").unwrap_err().contains("must be an integer in 3..=2048, found float 1.5"));
        assert!(parse("[emvs]\nmin_depth = nan\n").unwrap_err().contains("= NaN is out of range"));
    }
}
