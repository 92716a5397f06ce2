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
//! ([`EmvsConfig::default`], which are the values of the shipped file, the
//! built-in copy [`BUILTIN_CONFIG`] that `slamhdl emvs` uses without
//! `--config`). The file may be a hardware config of core `eventor` (it is:
//! `[design]`, `[eventor]`): the tables of the hardware schema
//! (`slamhdl_config::schema::TABLES`) are accepted and not looked at
//! (`slamhdl generate` validates them), and in such a file `[emvs]` is
//! optional (the defaults). Unknown tables and fields are refused. All problems of a
//! file are reported at once, one per line, in file order, as
//! `PATH:LINE:COL: message` (columns count characters), e.g.
//!
//! ```text
//! configs/eventor_davis.toml:5:9: field `emvs.dim_z` = 300 is out of range (allowed 1..=256)
//! configs/eventor_davis.toml:9:1: unknown field `emvs.votng`; expected one of: dim_x, ...
//! ```

use std::fmt;
use std::path::Path;

use serde::Serialize;
use slamhdl_config::reader::{read_text, FloatRange, NumberStyle, Tab, TomlReader};
use slamhdl_config::{ConfigError, DiagnosticKind};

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

/// Every problem of a config file (never empty), one per line, in file
/// order: the diagnostics of the workspace's shared TOML reader
/// ([`slamhdl_config::reader`]).
pub type EmvsConfigError = ConfigError;

/// The built-in copy of `configs/eventor_davis.toml`, the config of
/// `slamhdl emvs` without `--config` ([`EmvsConfig::builtin`]).
pub const BUILTIN_CONFIG: &str = include_str!("../../../configs/eventor_davis.toml");

/// The tables of a hardware config that an EMVS config may hold besides
/// `[emvs]`: those of the hardware schema, which `slamhdl-config` validates.
fn hardware_tables() -> Vec<&'static str> {
    slamhdl_config::schema::TABLES.iter().map(|t| t.name).collect()
}

/// Reads the fields of the `[emvs]` table `t` over the defaults.
fn read_table(r: &mut TomlReader<'_>, tab: &Tab<'_>) -> EmvsConfig {
    r.reject_unknown_fields(tab, FIELDS);
    let mut cfg = EmvsConfig::default();
    let at = |k: &str| tab.get(k).and_then(|(_, span)| span);
    let t = Some(tab);
    macro_rules! int {
        ($f:ident, $range:expr) => {
            if let Some(v) = r.int(t, stringify!($f), $range, Some(cfg.$f as i64)) {
                cfg.$f = v as _;
            }
        };
    }
    macro_rules! float {
        ($f:ident, $lo:expr, $hi:expr) => {
            if let Some(v) = r.float(t, stringify!($f), FloatRange::closed($lo, $hi), Some(cfg.$f)) {
                cfg.$f = v;
            }
        };
    }
    int!(dim_x, 3..=2048);
    int!(dim_y, 3..=2048);
    int!(dim_z, 1..=256);
    float!(min_depth, 0.01, 1000.0);
    float!(max_depth, 0.01, 1000.0);
    if let Some(s) = r.choice(t, "spacing", &["inverse", "linear"], Some("inverse")) {
        cfg.spacing = if s == "inverse" { Spacing::Inverse } else { Spacing::Linear };
    }
    if let Some(s) = r.choice(t, "voting", &["bilinear", "nearest"], Some("bilinear")) {
        cfg.voting = if s == "bilinear" { Voting::Bilinear } else { Voting::Nearest };
    }
    int!(packet_size, 1..=1 << 20);
    int!(pose_index, 0..=(1 << 20) - 1);
    if let Some(s) = r.choice(t, "reference", &["middle", "keyviews"], Some("middle")) {
        cfg.reference = if s == "middle" { Reference::Middle } else { Reference::Keyviews };
    }
    float!(keyview_distance, 0.001, 1000.0);
    // Odd sizes only: reported at the value, like a range.
    let odd = |r: &mut TomlReader<'_>, key: &str, range, default: u32, allowed: &str| -> u32 {
        match r.int(t, key, range, Some(i64::from(default))) {
            Some(v) if v % 2 == 1 => v as u32,
            Some(v) => {
                let field = format!("emvs.{key}");
                r.error(at(key), DiagnosticKind::InvalidValue, &field, format!("field `{field}` = {v} is not allowed (allowed {allowed})"));
                default
            }
            None => default,
        }
    };
    cfg.adaptive_threshold_kernel = odd(r, "adaptive_threshold_kernel", 3..=7, cfg.adaptive_threshold_kernel, "3, 5 or 7");
    int!(adaptive_threshold_c, -255..=255);
    cfg.median = odd(r, "median", 1..=15, cfg.median, "an odd number in 1..=15");
    int!(border, 0..=64);
    float!(outlier_radius, 0.0001, 100.0);
    int!(outlier_neighbours, 0..=10000);
    int!(sensor_width, 1..=4096);
    int!(sensor_height, 1..=4096);
    cfg.time_start = r.opt_float(tab, "time_start", FloatRange::closed(-1e12, 1e12)).ok().flatten();
    cfg.time_end = r.opt_float(tab, "time_end", FloatRange::closed(-1e12, 1e12)).ok().flatten();

    // Rules between fields, reported at the second field.
    if !r.failed("emvs.min_depth") && !r.failed("emvs.max_depth") && cfg.max_depth <= cfg.min_depth {
        let msg = format!(
            "field `emvs.max_depth` = {} must be greater than `emvs.min_depth` = {}",
            r.num(cfg.max_depth),
            r.num(cfg.min_depth)
        );
        r.error(at("max_depth").or_else(|| at("min_depth")), DiagnosticKind::Conflict, "emvs.max_depth", msg);
    }
    if cfg.pose_index >= cfg.packet_size {
        let msg = format!(
            "field `emvs.pose_index` = {} is out of range (allowed 0..={}, below `emvs.packet_size` = {})",
            cfg.pose_index,
            cfg.packet_size - 1,
            cfg.packet_size
        );
        r.error(at("pose_index").or_else(|| at("packet_size")), DiagnosticKind::Conflict, "emvs.pose_index", msg);
    }
    if let (Some(a), Some(b)) = (cfg.time_start, cfg.time_end) {
        if b <= a {
            let msg = format!("field `emvs.time_end` = {} must be greater than `emvs.time_start` = {}", r.num(b), r.num(a));
            r.error(at("time_end"), DiagnosticKind::Conflict, "emvs.time_end", msg);
        }
    }
    cfg
}

impl EmvsConfig {
    /// Reads and validates an EMVS config file (only an `[emvs]` table).
    pub fn from_file(path: &Path) -> Result<EmvsConfig, EmvsConfigError> {
        EmvsConfig::parse_str(path, &read_text(path, "config file")?)
    }

    /// Validates the text of an EMVS config file: an `[emvs]` table, or a
    /// hardware config (with `[design]`) whose `[emvs]` table, optional
    /// there, is read and whose other tables of the hardware schema are
    /// ignored; `path` is used in the messages only.
    pub fn parse_str(path: &Path, text: &str) -> Result<EmvsConfig, EmvsConfigError> {
        let mut r = TomlReader::new(path, text);
        let Some(doc) = r.parse() else {
            return Err(r.into_error());
        };
        let root = doc.as_table();
        let hardware = root.get("design").is_some_and(|i| !i.is_none());
        let note = |_: &str| {
            hardware.then(|| "a hardware config may also hold the tables of the hardware schema".to_string())
        };
        r.reject_unknown_tables(root, &["emvs"], &hardware_tables(), &note);
        let cfg = match r.table(root, "emvs", (!hardware).then_some("")) {
            Some(t) => Some(read_table(&mut r, &t)),
            None if hardware && !r.failed("emvs") => Some(EmvsConfig::default()),
            None => None,
        };
        r.finish(cfg)
    }

    /// The built-in config: [`BUILTIN_CONFIG`] read (the same values as
    /// [`EmvsConfig::default`]; a test checks it).
    pub fn builtin() -> Result<EmvsConfig, EmvsConfigError> {
        EmvsConfig::parse_str(Path::new("configs/eventor_davis.toml (built in)"), BUILTIN_CONFIG)
    }

    /// The `[emvs]` table of a hardware config file, `None` when it has
    /// none. Its other tables are not looked at: `slamhdl_config` validates
    /// them (it accepts `[emvs]` there and leaves it to this crate).
    pub fn from_hardware_file(path: &Path) -> Result<Option<EmvsConfig>, EmvsConfigError> {
        EmvsConfig::from_hardware_str(path, &read_text(path, "config file")?)
    }

    /// [`EmvsConfig::from_hardware_file`] of config text.
    pub fn from_hardware_str(path: &Path, text: &str) -> Result<Option<EmvsConfig>, EmvsConfigError> {
        let mut r = TomlReader::new(path, text);
        let Some(doc) = r.parse() else {
            return Err(r.into_error());
        };
        let cfg = r.table(doc.as_table(), "emvs", None).map(|t| read_table(&mut r, &t));
        r.finish(Some(cfg))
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
                NumberStyle::Float.fmt(self.min_depth),
                NumberStyle::Float.fmt(self.max_depth)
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
            return bad("outlier_radius", NumberStyle::Float.fmt(self.outlier_radius), "0.0001..=100.0");
        }
        if !(self.keyview_distance > 0.0 && self.keyview_distance.is_finite()) {
            return bad("keyview_distance", NumberStyle::Float.fmt(self.keyview_distance), "0.001..=1000.0");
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
        assert_eq!(lines[1], "configs/eventor_davis.toml:3:10: field `emvs.voting` = \"best\" is not allowed (allowed one of: \"bilinear\", \"nearest\")");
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
        // a hardware config: its tables are ignored, `[emvs]` is optional there
        assert_eq!(parse("[design]\nname = \"x\"\n[eventor]\npe_count = 99\n[emvs]\ndim_z = 7\n").unwrap().dim_z, 7);
        assert_eq!(parse("[design]\nname = \"x\"\n[eventor]\n").unwrap(), EmvsConfig::default());
        let e = parse("[design]\nname = \"x\"\n[eventr]\n[emvs]\n").unwrap_err();
        assert!(e.starts_with("configs/eventor_davis.toml:3:2: unknown table `[eventr]`; expected only the table `[emvs]` (a hardware config"), "{e}");
        assert!(parse("[emvs]\n[eventr]\n").unwrap_err().contains("unknown table `[eventr]`"));
        assert!(parse("emvs = 1\n[design]\nname = \"x\"\n").unwrap_err().contains("`emvs` must be a table"));
        assert_eq!(EmvsConfig::builtin().unwrap(), EmvsConfig::default());
        assert_eq!(parse("x = 1\n").unwrap_err().lines().count(), 2);
        assert!(parse("[emvs\n").unwrap_err().starts_with("configs/eventor_davis.toml:1:"));
        assert!(parse("emvs = 3\n").unwrap_err().contains("`emvs` must be a table"));
        assert!(parse("[emvs]\ndim_x = 1.5\n").unwrap_err().contains("must be an integer in 3..=2048, found float 1.5"));
        assert!(parse("[emvs]\nmin_depth = nan\n").unwrap_err().contains("= NaN is out of range"));
    }

    #[test]
    fn the_emvs_table_of_a_hardware_config() {
        let path = Path::new("configs/eventor.toml");
        let hw = "[design]\nname = \"eventor\"\ncore = \"fast\"\n[image]\nwidth = 240\nheight = 180\n[emvs]\ndim_z = 50\n";
        let c = EmvsConfig::from_hardware_str(path, hw).unwrap().unwrap();
        assert_eq!(c, EmvsConfig { dim_z: 50, ..EmvsConfig::default() });
        assert_eq!(EmvsConfig::from_hardware_str(path, "[design]\nname = \"x\"\n").unwrap(), None);
        let e = EmvsConfig::from_hardware_str(path, &hw.replace("dim_z = 50", "dim_z = 300\nvotng = 1")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "configs/eventor.toml:8:9: field `emvs.dim_z` = 300 is out of range (allowed 1..=256)\n\
             configs/eventor.toml:9:1: unknown field `emvs.votng`; expected one of: dim_x, dim_y, dim_z, min_depth, \
             max_depth, spacing, voting, packet_size, pose_index, reference, keyview_distance, adaptive_threshold_kernel, \
             adaptive_threshold_c, median, border, outlier_radius, outlier_neighbours, sensor_width, sensor_height, \
             time_start, time_end"
        );
        // slamhdl-config accepts the same file as a hardware config
        let parsed = slamhdl_config::parse_str(path, hw).unwrap().into_hardware().unwrap();
        assert_eq!(parsed.delegated, ["emvs"]);
        // `slamhdl emvs --config` reads it too, ignoring its hardware tables
        assert_eq!(EmvsConfig::parse_str(path, hw).unwrap(), c);
    }
}
