//! `fast.pixel_output`, the `[tessellation]` table and the rules between
//! fields (tile grid limits, at least one output).

use std::path::Path;

use proptest::prelude::*;
use slamhdl_config::schema::{
    schema_markdown, FieldSpec, MAX_TILES, MAX_TILE_COLUMNS, TESSELLATION_TILE_WIDTH,
};
use slamhdl_config::{
    parse_str, ConfigFile, CoreKind, DiagnosticKind, FastConfig, HardwareConfig, TessellationConfig,
};

const PATH: &str = "configs/t.toml";

/// A full config; line numbers below refer to it.
const FULL: &str = r#"[design]
name = "t"
core = "fast"

[image]
width = 640
height = 480

[fast]
threshold = 20
pixel_output = true

[tessellation]
enabled = true
tile_width = 32
tile_height = 24
"#;

/// Without `[fast]` and `[tessellation]`.
const MINIMAL: &str =
    "[design]\nname = \"t\"\ncore = \"fast\"\n\n[image]\nwidth = 640\nheight = 480\n";

fn ok(text: &str) -> HardwareConfig {
    match parse_str(Path::new(PATH), text) {
        Ok(ConfigFile::Hardware(c)) => c,
        other => panic!("expected a hardware config, got {other:?}"),
    }
}

fn errs(text: &str) -> Vec<String> {
    match parse_str(Path::new(PATH), text) {
        Ok(c) => panic!("expected an error, got {c:?}"),
        Err(e) => {
            let s = e.to_string();
            assert_eq!(s.lines().count(), e.diagnostics().len(), "{s}");
            s.lines().map(str::to_string).collect()
        }
    }
}

/// `FULL` with the line starting with `prefix` replaced by `new` (removed if empty).
fn with_line(prefix: &str, new: &str) -> String {
    let mut found = false;
    let mut out = String::new();
    for l in FULL.lines() {
        if l.starts_with(prefix) && !found {
            found = true;
            if !new.is_empty() {
                out.push_str(new);
                out.push('\n');
            }
        } else {
            out.push_str(l);
            out.push('\n');
        }
    }
    assert!(found, "no line starts with {prefix}");
    out
}

/// A config of the given image size with extra lines (tables) appended.
fn sized(width: u32, height: u32, extra: &str) -> String {
    format!("[design]\nname = \"t\"\ncore = \"fast\"\n[image]\nwidth = {width}\nheight = {height}\n{extra}")
}

#[test]
fn full_config() {
    let c = ok(FULL);
    assert!(c.core.as_fast().unwrap().fast.pixel_output);
    assert_eq!(
        c.core.as_fast().unwrap().tessellation,
        TessellationConfig {
            enabled: true,
            tile_width: 32,
            tile_height: 24
        }
    );
}

#[test]
fn defaults_when_the_table_is_absent() {
    let c = ok(MINIMAL);
    assert!(!c.core.as_fast().unwrap().fast.pixel_output);
    assert_eq!(
        c.core.as_fast().unwrap().tessellation,
        TessellationConfig {
            enabled: true,
            tile_width: 40,
            tile_height: 40
        }
    );
    assert_eq!(c.core.as_fast().unwrap().tessellation, TessellationConfig::default());
    assert_eq!(c.core.as_fast().unwrap().fast, FastConfig::default());
    // an empty table, and a table with some fields, take the other defaults
    let c = ok(&format!("{MINIMAL}[tessellation]\n[fast]\n"));
    assert_eq!(c.core.as_fast().unwrap().tessellation, TessellationConfig::default());
    assert!(!c.core.as_fast().unwrap().fast.pixel_output);
    let c = ok(&format!("{MINIMAL}[tessellation]\ntile_height = 20\n"));
    assert_eq!(
        c.core.as_fast().unwrap().tessellation,
        TessellationConfig {
            enabled: true,
            tile_width: 40,
            tile_height: 20
        }
    );
    // the shipped example spellings: inline table, dotted keys
    let c = ok(&format!(
        "fast = {{ pixel_output = true }}\ntessellation = {{ enabled = false }}\n{MINIMAL}"
    ));
    assert!(c.core.as_fast().unwrap().fast.pixel_output && !c.core.as_fast().unwrap().tessellation.enabled);
    let c = ok(&format!("tessellation.tile_width = 8\n{MINIMAL}"));
    assert_eq!(c.core.as_fast().unwrap().tessellation.tile_width, 8);
}

#[test]
fn wrong_types() {
    let cases = [
        ("pixel_output", "pixel_output = 1", "configs/t.toml:11:16: field `fast.pixel_output` must be a boolean (true or false), found integer 1"),
        ("pixel_output", "pixel_output = \"true\"", "configs/t.toml:11:16: field `fast.pixel_output` must be a boolean (true or false), found string \"true\""),
        ("pixel_output", "pixel_output = [true]", "configs/t.toml:11:16: field `fast.pixel_output` must be a boolean (true or false), found an array"),
        ("enabled", "enabled = \"yes\"", "configs/t.toml:14:11: field `tessellation.enabled` must be a boolean (true or false), found string \"yes\""),
        ("enabled", "enabled = 0", "configs/t.toml:14:11: field `tessellation.enabled` must be a boolean (true or false), found integer 0"),
        ("enabled", "enabled = { a = 1 }", "configs/t.toml:14:11: field `tessellation.enabled` must be a boolean (true or false), found an inline table"),
        ("tile_width", "tile_width = 40.0", "configs/t.toml:15:14: field `tessellation.tile_width` must be an integer in 1..=4096, found float 40.0"),
        ("tile_width", "tile_width = true", "configs/t.toml:15:14: field `tessellation.tile_width` must be an integer in 1..=4096, found boolean true"),
        ("tile_height", "tile_height = \"24\"", "configs/t.toml:16:15: field `tessellation.tile_height` must be an integer in 1..=4096, found string \"24\""),
        ("tile_height", "tile_height = 1979-05-27", "configs/t.toml:16:15: field `tessellation.tile_height` must be an integer in 1..=4096, found datetime 1979-05-27"),
    ];
    for (prefix, line, expected) in cases {
        assert_eq!(
            errs(&with_line(prefix, line)),
            vec![expected.to_string()],
            "{line}"
        );
        let e = parse_str(Path::new(PATH), &with_line(prefix, line)).unwrap_err();
        assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::WrongType);
    }
    assert_eq!(
        errs(&format!("tessellation = 5\n{MINIMAL}")),
        vec!["configs/t.toml:1:16: `tessellation` must be a table (`[tessellation]`), found integer 5"]
    );
    assert_eq!(
        errs(&format!("{MINIMAL}[[tessellation]]\n")),
        vec!["configs/t.toml:8:1: `tessellation` must be a table (`[tessellation]`), found an array of tables"]
    );
}

#[test]
fn out_of_range() {
    let cases = [
        ("tile_width", "tile_width = 0", "configs/t.toml:15:14: field `tessellation.tile_width` = 0 is out of range (allowed 1..=4096)"),
        ("tile_width", "tile_width = 4097", "configs/t.toml:15:14: field `tessellation.tile_width` = 4097 is out of range (allowed 1..=4096)"),
        ("tile_width", "tile_width = -40", "configs/t.toml:15:14: field `tessellation.tile_width` = -40 is out of range (allowed 1..=4096)"),
        ("tile_height", "tile_height = 0", "configs/t.toml:16:15: field `tessellation.tile_height` = 0 is out of range (allowed 1..=4096)"),
        ("tile_height", "tile_height = 9223372036854775807", "configs/t.toml:16:15: field `tessellation.tile_height` = 9223372036854775807 is out of range (allowed 1..=4096)"),
    ];
    for (prefix, line, expected) in cases {
        // no grid error on top of the range error
        assert_eq!(
            errs(&with_line(prefix, line)),
            vec![expected.to_string()],
            "{line}"
        );
    }
    // the bounds are inclusive (4096-pixel tiles: a 1 x 1 grid)
    let c = ok(&sized(
        4096,
        4096,
        "[tessellation]\ntile_width = 4096\ntile_height = 4096\n",
    ));
    assert_eq!(
        (c.core.as_fast().unwrap().tessellation.tile_width, c.core.as_fast().unwrap().tessellation.tile_height),
        (4096, 4096)
    );
    let c = ok(&sized(
        64,
        64,
        "[tessellation]\ntile_width = 1\ntile_height = 1\n",
    ));
    assert_eq!(
        (c.core.as_fast().unwrap().tessellation.tile_width, c.core.as_fast().unwrap().tessellation.tile_height),
        (1, 1)
    );
}

#[test]
fn unknown_fields() {
    assert_eq!(
        errs(&with_line("tile_width", "tile_size = 40")),
        vec!["configs/t.toml:15:1: unknown field `tessellation.tile_size`; expected one of: enabled, tile_width, tile_height"]
    );
    assert_eq!(
        errs(&format!("{FULL}[tessellation.grid]\nx = 1\n")),
        vec!["configs/t.toml:17:15: unknown field `tessellation.grid`; expected one of: enabled, tile_width, tile_height"]
    );
    assert_eq!(
        errs(&with_line("pixel_output", "pixel_outputs = true")),
        vec!["configs/t.toml:11:1: unknown field `fast.pixel_outputs`; expected one of: arc_length, threshold, pixel_output"]
    );
    assert_eq!(
        errs(&format!("{MINIMAL}[tesselation]\n")),
        vec!["configs/t.toml:8:2: unknown table `[tesselation]`; expected one of the tables: design, image, fast, tessellation, eventor, brief, correlator, kzkt"]
    );
}

#[test]
fn too_many_tile_columns() {
    // 4096 / 1 = 4096 columns; one 480-pixel tile row keeps the tile count at 4096
    let text = sized(
        4096,
        480,
        "[tessellation]\ntile_width = 1\ntile_height = 480\n",
    );
    assert_eq!(
        errs(&text),
        vec!["configs/t.toml:8:14: too many tile columns: ceil(`image.width` / `tessellation.tile_width`) = ceil(4096 / 1) = 4096, at most 256 are allowed"]
    );
    let e = parse_str(Path::new(PATH), &text).unwrap_err();
    let d = &e.diagnostics()[0];
    assert_eq!(d.kind, DiagnosticKind::Conflict);
    assert_eq!(d.field.as_deref(), Some("tessellation.tile_width"));

    // with more tile rows, the tile count is reported too, at the header (no tile_height)
    assert_eq!(
        errs(&sized(4096, 480, "[tessellation]\ntile_width = 1\n")),
        vec![
            "configs/t.toml:7:1: too many tiles: ceil(`image.width` / `tessellation.tile_width`) * ceil(`image.height` / `tessellation.tile_height`) = ceil(4096 / 1) * ceil(480 / 40) = 4096 * 12 = 49152, at most 4096 are allowed",
            "configs/t.toml:8:14: too many tile columns: ceil(`image.width` / `tessellation.tile_width`) = ceil(4096 / 1) = 4096, at most 256 are allowed",
        ]
    );

    // exactly 256 columns is fine, 257 is not (ceil: 257 pixels of 1, 513 of 2)
    ok(&sized(
        256,
        16,
        "[tessellation]\ntile_width = 1\ntile_height = 1\n",
    ));
    ok(&sized(
        512,
        16,
        "[tessellation]\ntile_width = 2\ntile_height = 1\n",
    ));
    assert_eq!(
        errs(&sized(513, 7, "[tessellation]\ntile_width = 2\ntile_height = 7\n")),
        vec!["configs/t.toml:8:14: too many tile columns: ceil(`image.width` / `tessellation.tile_width`) = ceil(513 / 2) = 257, at most 256 are allowed"]
    );
}

#[test]
fn too_many_tiles() {
    // the default 40 x 40 tiles do not fit 4096 x 4096; no [tessellation]: at image.height
    let text = sized(4096, 4096, "");
    assert_eq!(
        errs(&text),
        vec!["configs/t.toml:6:10: too many tiles: ceil(`image.width` / `tessellation.tile_width`) * ceil(`image.height` / `tessellation.tile_height`) = ceil(4096 / 40) * ceil(4096 / 40) = 103 * 103 = 10609, at most 4096 are allowed"]
    );
    let d = &parse_str(Path::new(PATH), &text).unwrap_err().diagnostics()[0].clone();
    assert_eq!(d.kind, DiagnosticKind::Conflict);
    assert_eq!(d.field.as_deref(), Some("image.height"));

    // an empty [tessellation]: at its header
    let e = parse_str(Path::new(PATH), &sized(4096, 4096, "\n[tessellation]\n")).unwrap_err();
    let d = &e.diagnostics()[0];
    assert_eq!(e.diagnostics().len(), 1);
    assert_eq!(
        (d.location.unwrap().line, d.location.unwrap().column),
        (8, 1)
    );
    assert_eq!(d.field.as_deref(), Some("tessellation.tile_height"));

    // at tile_height when it is written, else at the [tessellation] header
    let e = errs(&sized(
        4096,
        4096,
        "[tessellation]\ntile_width = 64\ntile_height = 32\n",
    ));
    assert_eq!(e.len(), 1);
    assert!(
        e[0].starts_with("configs/t.toml:9:15: too many tiles: "),
        "{e:?}"
    );
    assert!(
        e[0].ends_with("= 64 * 128 = 8192, at most 4096 are allowed"),
        "{e:?}"
    );
    let e = errs(&sized(4096, 4096, "[tessellation]\ntile_width = 32\n"));
    assert_eq!(e.len(), 1);
    assert!(
        e[0].starts_with("configs/t.toml:7:1: too many tiles: "),
        "{e:?}"
    );
    assert!(
        e[0].ends_with("= 128 * 103 = 13184, at most 4096 are allowed"),
        "{e:?}"
    );

    // exactly 4096 tiles is fine
    ok(&sized(
        4096,
        4096,
        "[tessellation]\ntile_width = 64\ntile_height = 64\n",
    ));
    ok(&sized(
        640,
        480,
        "[tessellation]\ntile_width = 10\ntile_height = 8\n",
    )); // 64 * 60 = 3840
}

#[test]
fn grid_limits_only_with_tessellation_enabled_and_valid_sizes() {
    // disabled: any grid, as long as there is another output
    let c = ok(&sized(
        4096,
        4096,
        "[fast]\npixel_output = true\n[tessellation]\nenabled = false\ntile_width = 1\ntile_height = 1\n",
    ));
    assert!(!c.core.as_fast().unwrap().tessellation.enabled);
    // an invalid image size or tile size is reported alone
    assert_eq!(
        errs(&sized(5000, 4096, "[tessellation]\ntile_width = 1\n")),
        vec!["configs/t.toml:5:9: field `image.width` = 5000 is out of range (allowed 7..=4096)"]
    );
    assert_eq!(
        errs(&sized(4096, 4096, "[tessellation]\ntile_width = 0\n")),
        vec!["configs/t.toml:8:14: field `tessellation.tile_width` = 0 is out of range (allowed 1..=4096)"]
    );
    // a wrong-typed `enabled` is reported alone too
    assert_eq!(
        errs(&sized(4096, 4096, "[tessellation]\nenabled = 1\ntile_width = 1\n")),
        vec!["configs/t.toml:8:11: field `tessellation.enabled` must be a boolean (true or false), found integer 1"]
    );
}

#[test]
fn at_least_one_output() {
    let no_output = "configs/t.toml:14:11: the design would have no output: set fast.pixel_output = true or tessellation.enabled = true";
    let text = with_line("pixel_output", "pixel_output = false")
        .replace("enabled = true", "enabled = false");
    assert_eq!(errs(&text), vec![no_output]);
    let e = parse_str(Path::new(PATH), &text).unwrap_err();
    assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::Conflict);
    assert_eq!(
        e.diagnostics()[0].field.as_deref(),
        Some("tessellation.enabled")
    );
    // pixel_output absent is false too
    assert_eq!(
        errs(&with_line("pixel_output", "").replace("enabled = true", "enabled = false")),
        vec!["configs/t.toml:13:11: the design would have no output: set fast.pixel_output = true or tessellation.enabled = true"]
    );
    assert_eq!(
        errs(&format!("{MINIMAL}[tessellation]\nenabled = false\n")),
        vec!["configs/t.toml:9:11: the design would have no output: set fast.pixel_output = true or tessellation.enabled = true"]
    );
    // either output alone, or both, is fine
    let c = ok(&FULL.replace("enabled = true", "enabled = false"));
    assert!(c.core.as_fast().unwrap().fast.pixel_output && !c.core.as_fast().unwrap().tessellation.enabled);
    let c = ok(&with_line("pixel_output", "pixel_output = false"));
    assert!(!c.core.as_fast().unwrap().fast.pixel_output && c.core.as_fast().unwrap().tessellation.enabled);
    ok(FULL);
}

#[test]
fn all_errors_are_collected_in_file_order() {
    let text = r#"[design]
name = "t"
core = "fast"
[image]
width = 4096
height = "480"
[fast]
pixel_output = 1
[tessellation]
enabled = false
tile_width = 0
tile_height = 10
depth = 2
"#;
    assert_eq!(
        errs(text),
        vec![
            "configs/t.toml:6:10: field `image.height` must be an integer in 7..=4096, found string \"480\"",
            "configs/t.toml:8:16: field `fast.pixel_output` must be a boolean (true or false), found integer 1",
            "configs/t.toml:11:14: field `tessellation.tile_width` = 0 is out of range (allowed 1..=4096)",
            "configs/t.toml:13:1: unknown field `tessellation.depth`; expected one of: enabled, tile_width, tile_height",
        ]
    );
    // rule violations sit among the other errors, in file order
    let text = "[design]\nname = \"t\"\ncore = \"fast\"\nclock_mhz = 0\n[image]\nwidth = 4096\nheight = 480\n\
                [fast]\nthreshold = 0\n[tessellation]\ntile_width = 1\ntile_height = 480\n";
    assert_eq!(
        errs(text),
        vec![
            "configs/t.toml:4:13: field `design.clock_mhz` = 0.0 is out of range (allowed 1.0..=500.0)",
            "configs/t.toml:9:13: field `fast.threshold` = 0 is out of range (allowed 1..=255)",
            "configs/t.toml:11:14: too many tile columns: ceil(`image.width` / `tessellation.tile_width`) = ceil(4096 / 1) = 4096, at most 256 are allowed",
        ]
    );
}

#[test]
fn overrides() {
    let c = ok(MINIMAL);
    // with_tiles
    let t = c.with_tiles(16, 8).unwrap();
    assert_eq!(
        (t.core.as_fast().unwrap().tessellation.tile_width, t.core.as_fast().unwrap().tessellation.tile_height),
        (16, 8)
    );
    assert_eq!(t.source_hash, c.source_hash);
    assert_eq!(
        c.with_tiles(0, 40).unwrap_err().to_string(),
        "configs/t.toml: --tile-width: `tessellation.tile_width` = 0 is out of range (allowed 1..=4096)"
    );
    assert_eq!(
        c.with_tiles(40, 5000).unwrap_err().to_string(),
        "configs/t.toml: --tile-height: `tessellation.tile_height` = 5000 is out of range (allowed 1..=4096)"
    );
    let e = c.with_tiles(2, 480).unwrap_err();
    assert_eq!(
        e.to_string(),
        "configs/t.toml: --tile-width: too many tile columns: ceil(`image.width` / `tessellation.tile_width`) = ceil(640 / 2) = 320, at most 256 are allowed"
    );
    assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::Conflict);
    assert_eq!(
        e.diagnostics()[0].field.as_deref(),
        Some("tessellation.tile_width")
    );
    assert_eq!(
        c.with_tiles(10, 1).unwrap_err().to_string(),
        "configs/t.toml: --tile-width, --tile-height: too many tiles: ceil(`image.width` / `tessellation.tile_width`) * ceil(`image.height` / `tessellation.tile_height`) = ceil(640 / 10) * ceil(480 / 1) = 64 * 480 = 30720, at most 4096 are allowed"
    );
    assert!(c.with_tiles(i64::MIN, i64::MAX).is_err());

    // an image-size override can make the grid too large
    assert_eq!(
        c.with_image_size(4096, 4096).unwrap_err().to_string(),
        "configs/t.toml: --width, --height: too many tiles: ceil(`image.width` / `tessellation.tile_width`) * ceil(`image.height` / `tessellation.tile_height`) = ceil(4096 / 40) * ceil(4096 / 40) = 103 * 103 = 10609, at most 4096 are allowed"
    );
    assert_eq!(c.with_image_size(4096, 1000).unwrap().core.as_fast().unwrap().image.width, 4096);
    // range errors come first; the rules are checked only when all are in range
    assert_eq!(
        c.with_image_size(4096, 5000).unwrap_err().to_string(),
        "configs/t.toml: --height: `image.height` = 5000 is out of range (allowed 7..=4096)"
    );
    // without tessellation the grid does not matter
    let pixels_only = ok(&format!(
        "{MINIMAL}[fast]\npixel_output = true\n[tessellation]\nenabled = false\n"
    ));
    assert_eq!(
        pixels_only
            .with_image_size(4096, 4096)
            .unwrap()
            .core
            .as_fast()
            .unwrap()
            .image
            .height,
        4096
    );
    assert!(pixels_only.with_tiles(1, 1).is_ok());

    // the generic override, and the others, still work
    assert_eq!(
        c.with_int_override("--tw", "tessellation.tile_width", 64)
            .unwrap()
            .core
            .as_fast()
            .unwrap()
            .tessellation
            .tile_width,
        64
    );
    assert_eq!(
        c.with_int_override("--tw", "tessellation.tile_width", 1).unwrap_err().to_string(),
        "configs/t.toml: --tw: too many tile columns: ceil(`image.width` / `tessellation.tile_width`) = ceil(640 / 1) = 640, at most 256 are allowed\n\
         configs/t.toml: --tw: too many tiles: ceil(`image.width` / `tessellation.tile_width`) * ceil(`image.height` / `tessellation.tile_height`) = ceil(640 / 1) * ceil(480 / 40) = 640 * 12 = 7680, at most 4096 are allowed"
    );
    assert_eq!(c.with_threshold(7).unwrap().core.as_fast().unwrap().fast.threshold, 7);
    assert_eq!(
        c.with_int_override("--p", "fast.pixel_output", 1)
            .unwrap_err()
            .diagnostics()[0]
            .kind,
        DiagnosticKind::UnknownField
    );
}

#[test]
fn schema_lists_the_new_fields() {
    let md = schema_markdown();
    assert!(
        md.contains("| `fast.pixel_output` | boolean | `false` | `true` or `false` |"),
        "{md}"
    );
    assert!(
        md.contains("| `tessellation.enabled` | boolean | `true` | `true` or `false` |"),
        "{md}"
    );
    assert!(
        md.contains("| `tessellation.tile_width` | integer | `40` | `1..=4096` |"),
        "{md}"
    );
    assert!(
        md.contains("| `tessellation.tile_height` | integer | `40` | `1..=4096` |"),
        "{md}"
    );
    assert!(matches!(
        FieldSpec::find("fast.pixel_output"),
        Some(FieldSpec::Bool(f)) if f.default == Some(false)
    ));
    assert_eq!(TESSELLATION_TILE_WIDTH.allowed(), "1..=4096");
    assert_eq!((MAX_TILE_COLUMNS, MAX_TILES), (256, 4096));
    assert!(CoreKind::Fast.tables().contains(&"tessellation"));
}

/// Fragments that look like configs with the new fields.
fn fragment() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("[design]\nname = \"t\"\ncore = \"fast\"\n".to_string()),
        Just("[fast]\n".to_string()),
        Just("[tessellation]\n".to_string()),
        "\\[image\\]\nwidth = [0-9]{1,4}\nheight = [0-9]{1,4}\n",
        "(pixel_output|enabled) = (true|false|1|\"x\")\n",
        "(tile_width|tile_height|width|height) = -?[0-9]{1,5}\n",
        "tessellation\\.(enabled = (true|false)|tile_width = [0-9]{1,3})\n",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Whatever is accepted obeys the rules; whatever is rejected is reported.
    #[test]
    fn accepted_configs_obey_the_rules(parts in prop::collection::vec(fragment(), 0..10)) {
        match parse_str(Path::new("c.toml"), &parts.concat()) {
            Ok(ConfigFile::Hardware(c)) => {
                let t = c.core.as_fast().unwrap().tessellation;
                prop_assert!((1..=4096).contains(&t.tile_width));
                prop_assert!((1..=4096).contains(&t.tile_height));
                prop_assert!(c.core.as_fast().unwrap().fast.pixel_output || t.enabled);
                if t.enabled {
                    let cols = c.core.as_fast().unwrap().image.width.div_ceil(t.tile_width);
                    let rows = c.core.as_fast().unwrap().image.height.div_ceil(t.tile_height);
                    prop_assert!(u64::from(cols) <= MAX_TILE_COLUMNS);
                    prop_assert!(u64::from(cols) * u64::from(rows) <= MAX_TILES);
                }
            }
            Ok(ConfigFile::NonHardware { .. }) => {}
            Err(e) => {
                let s = e.to_string();
                prop_assert_eq!(s.lines().count(), e.diagnostics().len());
                for line in s.lines() {
                    prop_assert!(line.starts_with("c.toml"), "{}", line);
                }
            }
        }
    }
}
