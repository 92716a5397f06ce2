//! Parsing and validation: every diagnostic names the file, the position,
//! the field and what is allowed.

use std::path::Path;

use slamhdl_config::{
    parse_bytes, parse_file, parse_hardware_file, parse_str, ConfigFile, CoreKind, DiagnosticKind,
    HardwareConfig,
};

const PATH: &str = "configs/fast_vga.toml";

/// The example of the schema; line numbers below refer to it.
const VALID: &str = r#"# configs/fast_vga.toml
[design]
name = "fast_vga"
core = "fast"
clock_mhz = 100.0

[image]
width = 640
height = 480

[fast]
arc_length = 9
threshold = 20
"#;

fn ok(text: &str) -> HardwareConfig {
    match parse_str(Path::new(PATH), text) {
        Ok(ConfigFile::Hardware(c)) => c,
        other => panic!("expected a hardware config, got {other:?}"),
    }
}

/// The diagnostics of `text`, one string per line.
fn errs(text: &str) -> Vec<String> {
    match parse_str(Path::new(PATH), text) {
        Ok(c) => panic!("expected an error, got {c:?}"),
        Err(e) => {
            let s = e.to_string();
            let lines: Vec<String> = s.lines().map(str::to_string).collect();
            assert_eq!(
                lines.len(),
                e.diagnostics().len(),
                "one line per diagnostic: {s}"
            );
            lines
        }
    }
}

/// `VALID` with the line starting with `prefix` replaced by `new` (or removed if empty).
fn with_line(prefix: &str, new: &str) -> String {
    let mut found = false;
    let mut out = String::new();
    for l in VALID.lines() {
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

#[test]
fn valid_example() {
    let c = ok(VALID);
    assert_eq!(c.path, Path::new(PATH));
    assert_eq!(c.name, "fast_vga");
    assert_eq!(c.core.kind(), CoreKind::Fast);
    assert_eq!(c.clock_mhz, 100.0);
    assert_eq!((c.core.as_fast().unwrap().image.width, c.core.as_fast().unwrap().image.height), (640, 480));
    assert_eq!((c.core.as_fast().unwrap().fast.arc_length, c.core.as_fast().unwrap().fast.threshold), (9, 20));
    assert_eq!(c.source_hash.len(), 64);
    assert!(c
        .source_hash
        .chars()
        .all(|ch| ch.is_ascii_hexdigit() && !ch.is_ascii_uppercase()));
    assert_eq!(c.config_hash_short(), &c.source_hash[..16]);
}

#[test]
fn source_hash_is_sha256_of_bytes() {
    // sha256("") and a changed file changes the hash
    let c = ok(VALID);
    let c2 = ok(&VALID.replace("# configs", "#  configs"));
    assert_ne!(c.source_hash, c2.source_hash);
    let empty_hash = "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855";
    assert_ne!(c.source_hash, empty_hash);
    // parse_bytes and parse_str agree
    match parse_bytes(Path::new(PATH), VALID.as_bytes()).unwrap() {
        ConfigFile::Hardware(b) => assert_eq!(b, c),
        other => panic!("{other:?}"),
    }
}

#[test]
fn defaults() {
    let text = "[design]\nname = \"d\"\ncore = \"fast\"\n[image]\nwidth = 7\nheight = 4096\n";
    let c = ok(text);
    assert_eq!(c.clock_mhz, 100.0);
    assert_eq!(c.core.as_fast().unwrap().fast.arc_length, 9);
    assert_eq!(c.core.as_fast().unwrap().fast.threshold, 20);
    assert_eq!((c.core.as_fast().unwrap().image.width, c.core.as_fast().unwrap().image.height), (7, 4096));
}

#[test]
fn alternative_toml_spellings() {
    // inline tables, dotted keys, integer clock, hex integers, CRLF, BOM
    let text = "\u{feff}design = { name = \"a_1\", core = \"fast\", clock_mhz = 125 }\r\n\
                image.width = 0x280\r\nimage.height = 480\r\n[fast]\r\narc_length = 12\r\nthreshold = 255\r\n";
    let c = ok(text);
    assert_eq!(c.clock_mhz, 125.0);
    assert_eq!(c.core.as_fast().unwrap().image.width, 640);
    assert_eq!((c.core.as_fast().unwrap().fast.arc_length, c.core.as_fast().unwrap().fast.threshold), (12, 255));
}

#[test]
fn every_int_field_out_of_range_names_file_position_field_range() {
    let cases = [
        ("width", "width = 6", "configs/fast_vga.toml:8:9: field `image.width` = 6 is out of range (allowed 7..=4096)"),
        ("width", "width = 4097", "configs/fast_vga.toml:8:9: field `image.width` = 4097 is out of range (allowed 7..=4096)"),
        ("height", "height = 0", "configs/fast_vga.toml:9:10: field `image.height` = 0 is out of range (allowed 7..=4096)"),
        ("height", "height = 100000", "configs/fast_vga.toml:9:10: field `image.height` = 100000 is out of range (allowed 7..=4096)"),
        ("arc_length", "arc_length = 13", "configs/fast_vga.toml:12:14: field `fast.arc_length` = 13 is out of range (allowed 9..=12)"),
        ("arc_length", "arc_length = 8", "configs/fast_vga.toml:12:14: field `fast.arc_length` = 8 is out of range (allowed 9..=12)"),
        ("threshold", "threshold = 0", "configs/fast_vga.toml:13:13: field `fast.threshold` = 0 is out of range (allowed 1..=255)"),
        ("threshold", "threshold = 256", "configs/fast_vga.toml:13:13: field `fast.threshold` = 256 is out of range (allowed 1..=255)"),
        ("threshold", "threshold = -1", "configs/fast_vga.toml:13:13: field `fast.threshold` = -1 is out of range (allowed 1..=255)"),
        ("threshold", "threshold = 9223372036854775807", "configs/fast_vga.toml:13:13: field `fast.threshold` = 9223372036854775807 is out of range (allowed 1..=255)"),
        ("threshold", "threshold = -9223372036854775808", "configs/fast_vga.toml:13:13: field `fast.threshold` = -9223372036854775808 is out of range (allowed 1..=255)"),
        ("clock_mhz", "clock_mhz = 500.5", "configs/fast_vga.toml:5:13: field `design.clock_mhz` = 500.5 is out of range (allowed 1.0..=500.0)"),
        ("clock_mhz", "clock_mhz = 0.5", "configs/fast_vga.toml:5:13: field `design.clock_mhz` = 0.5 is out of range (allowed 1.0..=500.0)"),
        ("clock_mhz", "clock_mhz = -100", "configs/fast_vga.toml:5:13: field `design.clock_mhz` = -100.0 is out of range (allowed 1.0..=500.0)"),
        ("clock_mhz", "clock_mhz = inf", "configs/fast_vga.toml:5:13: field `design.clock_mhz` = inf is out of range (allowed 1.0..=500.0)"),
        ("clock_mhz", "clock_mhz = nan", "configs/fast_vga.toml:5:13: field `design.clock_mhz` = NaN is out of range (allowed 1.0..=500.0)"),
    ];
    for (prefix, line, expected) in cases {
        assert_eq!(
            errs(&with_line(prefix, line)),
            vec![expected.to_string()],
            "{line}"
        );
    }
}

#[test]
fn range_bounds_are_inclusive() {
    for (prefix, line) in [
        ("width", "width = 7"),
        ("width", "width = 4096"),
        ("height", "height = 7"),
        ("height", "height = 4096"),
        ("arc_length", "arc_length = 12"),
        ("threshold", "threshold = 1"),
        ("threshold", "threshold = 255"),
        ("clock_mhz", "clock_mhz = 1.0"),
        ("clock_mhz", "clock_mhz = 500"),
    ] {
        ok(&with_line(prefix, line));
    }
}

#[test]
fn kinds_and_fields_are_machine_readable() {
    let e = parse_str(Path::new(PATH), &with_line("arc_length", "arc_length = 13")).unwrap_err();
    let d = &e.diagnostics()[0];
    assert_eq!(d.kind, DiagnosticKind::OutOfRange);
    assert_eq!(d.field.as_deref(), Some("fast.arc_length"));
    let loc = d.location.unwrap();
    assert_eq!((loc.line, loc.column), (12, 14));
    assert_eq!(
        e.render_prefixed("error: "),
        "error: configs/fast_vga.toml:12:14: field `fast.arc_length` = 13 is out of range (allowed 9..=12)"
    );
}

#[test]
fn names() {
    let cases = [
        ("name = \"Fast_vga\"", "configs/fast_vga.toml:3:8: field `design.name` = \"Fast_vga\" is not a valid name: it must start with a lowercase letter a-z, not 'F' (allowed ^[a-z][a-z0-9_]{0,39}$)"),
        ("name = \"1fast\"", "configs/fast_vga.toml:3:8: field `design.name` = \"1fast\" is not a valid name: it must start with a lowercase letter a-z, not '1' (allowed ^[a-z][a-z0-9_]{0,39}$)"),
        ("name = \"fast-vga\"", "configs/fast_vga.toml:3:8: field `design.name` = \"fast-vga\" is not a valid name: it may contain only lowercase letters a-z, digits and `_`, not '-' (allowed ^[a-z][a-z0-9_]{0,39}$)"),
        ("name = \"\"", "configs/fast_vga.toml:3:8: field `design.name` = \"\" is not a valid name: it is empty (allowed ^[a-z][a-z0-9_]{0,39}$)"),
        ("name = \"module\"", "configs/fast_vga.toml:3:8: field `design.name` = \"module\" is a Verilog/SystemVerilog keyword and cannot prefix module names; choose another name"),
        ("name = \"logic\"", "configs/fast_vga.toml:3:8: field `design.name` = \"logic\" is a Verilog/SystemVerilog keyword and cannot prefix module names; choose another name"),
        ("name = \"a2345678901234567890123456789012345678901\"", "configs/fast_vga.toml:3:8: field `design.name` = \"a2345678901234567890123456789012345678901\" is not a valid name: it is 41 characters long, at most 40 are allowed (allowed ^[a-z][a-z0-9_]{0,39}$)"),
    ];
    for (line, expected) in cases {
        assert_eq!(
            errs(&with_line("name", line)),
            vec![expected.to_string()],
            "{line}"
        );
    }
    // 40 characters is fine, and so are digits and underscores after the first letter
    ok(&with_line(
        "name",
        "name = \"a234567890123456789012345678901234567890\"",
    ));
    ok(&with_line("name", "name = \"f_9_\""));
    // non-ASCII and control characters are reported, escaped
    let e = errs(&with_line("name", "name = \"fäst\""));
    assert!(e[0].contains("not 'ä'"), "{e:?}");
    let e = errs(&with_line("name", "name = \"a\\u0000b\""));
    assert!(e[0].contains("\"a\\0b\""), "{e:?}");
}

#[test]
fn core() {
    assert_eq!(
        errs(&with_line("core", "core = \"orb\"")),
        vec!["configs/fast_vga.toml:4:8: field `design.core` = \"orb\" is not allowed (allowed one of: \"fast\", \"eventor\", \"slam_frontend\", \"kzkt\")"]
    );
    assert_eq!(
        errs(&with_line("core", "core = \"FAST\"")),
        vec!["configs/fast_vga.toml:4:8: field `design.core` = \"FAST\" is not allowed (allowed one of: \"fast\", \"eventor\", \"slam_frontend\", \"kzkt\")"]
    );
}

#[test]
fn unknown_field() {
    assert_eq!(
        errs(&with_line("arc_length", "arclength = 9")),
        vec!["configs/fast_vga.toml:12:1: unknown field `fast.arclength`; expected one of: arc_length, threshold, pixel_output"]
    );
    assert_eq!(
        errs(&with_line("clock_mhz", "clock = 100.0")),
        vec!["configs/fast_vga.toml:5:1: unknown field `design.clock`; expected one of: name, core, clock_mhz"]
    );
    assert_eq!(
        errs(&with_line("height", "height = 480\ndepth = 3")),
        vec!["configs/fast_vga.toml:10:1: unknown field `image.depth`; expected one of: width, height"]
    );
    // a sub-table of a known table is an unknown field too
    assert_eq!(
        errs(&format!("{VALID}[fast.extra]\nx = 1\n")),
        vec!["configs/fast_vga.toml:14:7: unknown field `fast.extra`; expected one of: arc_length, threshold, pixel_output"]
    );
}

#[test]
fn unknown_table() {
    assert_eq!(
        errs(&format!("{VALID}\n[orb]\nlevels = 8\n")),
        vec!["configs/fast_vga.toml:15:2: unknown table `[orb]`; expected one of the tables: design, image, fast, tessellation, eventor, brief, correlator, kzkt"]
    );
    assert_eq!(
        errs(&format!("version = 1\n{VALID}")),
        vec!["configs/fast_vga.toml:1:1: unknown top-level field `version`; expected one of the tables: design, image, fast, tessellation, eventor, brief, correlator, kzkt"]
    );
    // [scene] together with [design] is a hardware config with an unknown table
    assert_eq!(
        errs(&format!("{VALID}[scene]\n")),
        vec!["configs/fast_vga.toml:14:2: unknown table `[scene]`; expected one of the tables: design, image, fast, tessellation, eventor, brief, correlator, kzkt"]
    );
}

#[test]
fn wrong_types() {
    let cases = [
        ("width", "width = \"640\"", "configs/fast_vga.toml:8:9: field `image.width` must be an integer in 7..=4096, found string \"640\""),
        ("width", "width = 640.0", "configs/fast_vga.toml:8:9: field `image.width` must be an integer in 7..=4096, found float 640.0"),
        ("threshold", "threshold = 20.5", "configs/fast_vga.toml:13:13: field `fast.threshold` must be an integer in 1..=255, found float 20.5"),
        ("threshold", "threshold = true", "configs/fast_vga.toml:13:13: field `fast.threshold` must be an integer in 1..=255, found boolean true"),
        ("threshold", "threshold = [20]", "configs/fast_vga.toml:13:13: field `fast.threshold` must be an integer in 1..=255, found an array"),
        ("threshold", "threshold = { a = 1 }", "configs/fast_vga.toml:13:13: field `fast.threshold` must be an integer in 1..=255, found an inline table"),
        ("threshold", "threshold = 1979-05-27", "configs/fast_vga.toml:13:13: field `fast.threshold` must be an integer in 1..=255, found datetime 1979-05-27"),
        ("clock_mhz", "clock_mhz = \"100\"", "configs/fast_vga.toml:5:13: field `design.clock_mhz` must be a number in 1.0..=500.0, found string \"100\""),
        ("name", "name = 5", "configs/fast_vga.toml:3:8: field `design.name` must be a string matching ^[a-z][a-z0-9_]{0,39}$, found integer 5"),
        ("core", "core = [\"fast\"]", "configs/fast_vga.toml:4:8: field `design.core` must be a string, one of: \"fast\", \"eventor\", \"slam_frontend\", \"kzkt\", found an array"),
    ];
    for (prefix, line, expected) in cases {
        assert_eq!(
            errs(&with_line(prefix, line)),
            vec![expected.to_string()],
            "{line}"
        );
    }
    // a table where a table is expected is fine, a value is not
    assert_eq!(
        errs("design = 5\n[image]\nwidth = 640\nheight = 480\n"),
        vec!["configs/fast_vga.toml:1:10: `design` must be a table (`[design]`), found integer 5"]
    );
    assert_eq!(
        errs(&VALID.replace("[fast]", "[[fast]]")),
        vec!["configs/fast_vga.toml:11:1: `fast` must be a table (`[fast]`), found an array of tables"]
    );
}

#[test]
fn missing_required() {
    assert_eq!(
        errs(&with_line("name", "")),
        vec!["configs/fast_vga.toml:2:1: missing required field `design.name` (string matching ^[a-z][a-z0-9_]{0,39}$) in table `[design]`"]
    );
    assert_eq!(
        errs(&with_line("core", "")),
        vec!["configs/fast_vga.toml:2:1: missing required field `design.core` (string, one of: \"fast\", \"eventor\", \"slam_frontend\", \"kzkt\") in table `[design]`"]
    );
    assert_eq!(
        errs(&with_line("width", "")),
        vec!["configs/fast_vga.toml:7:1: missing required field `image.width` (integer, allowed 7..=4096) in table `[image]`"]
    );
    let no_image = "[design]\nname = \"x\"\ncore = \"fast\"\n";
    assert_eq!(
        errs(no_image),
        vec!["configs/fast_vga.toml: missing required table `[image]` (with `width` and `height`)"]
    );
    let e = parse_str(Path::new(PATH), no_image).unwrap_err();
    assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::MissingTable);
    assert_eq!(e.diagnostics()[0].location, None);
}

#[test]
fn all_errors_are_collected_in_file_order() {
    let text = r#"[design]
name = "module"
core = "orb"
clock_mhz = 0
colour = "red"

[image]
width = 5
height = "480"

[fast]
arclength = 13
threshold = 300

[orb]
"#;
    assert_eq!(
        errs(text),
        vec![
            "configs/fast_vga.toml:2:8: field `design.name` = \"module\" is a Verilog/SystemVerilog keyword and cannot prefix module names; choose another name",
            "configs/fast_vga.toml:3:8: field `design.core` = \"orb\" is not allowed (allowed one of: \"fast\", \"eventor\", \"slam_frontend\", \"kzkt\")",
            "configs/fast_vga.toml:4:13: field `design.clock_mhz` = 0.0 is out of range (allowed 1.0..=500.0)",
            "configs/fast_vga.toml:5:1: unknown field `design.colour`; expected one of: name, core, clock_mhz",
            "configs/fast_vga.toml:8:9: field `image.width` = 5 is out of range (allowed 7..=4096)",
            "configs/fast_vga.toml:9:10: field `image.height` must be an integer in 7..=4096, found string \"480\"",
            "configs/fast_vga.toml:12:1: unknown field `fast.arclength`; expected one of: arc_length, threshold, pixel_output",
            "configs/fast_vga.toml:13:13: field `fast.threshold` = 300 is out of range (allowed 1..=255)",
            "configs/fast_vga.toml:15:2: unknown table `[orb]`; expected one of the tables: design, image, fast, tessellation, eventor, brief, correlator, kzkt",
        ]
    );
}

#[test]
fn syntax_errors_have_toml_message_and_position() {
    let e = errs("[design\nname = \"x\"\n");
    assert_eq!(e.len(), 1);
    assert!(
        e[0].starts_with("configs/fast_vga.toml:1:8: TOML syntax error: "),
        "{e:?}"
    );
    assert!(e[0].contains("invalid table header"), "{e:?}");

    let e = errs(&with_line("name", "name = \"x\"\nname = \"y\""));
    assert!(
        e[0].starts_with("configs/fast_vga.toml:4:1: TOML syntax error: duplicate key `name`"),
        "{e:?}"
    );

    // integers beyond i64, and a float overflowing to infinity, are syntax errors, not panics
    let e = errs(&with_line(
        "threshold",
        "threshold = 99999999999999999999999999",
    ));
    assert!(
        e[0].starts_with("configs/fast_vga.toml:13:13: TOML syntax error: "),
        "{e:?}"
    );
    let e = errs(&with_line(
        "threshold",
        "threshold = -99999999999999999999999999",
    ));
    assert!(
        e[0].starts_with("configs/fast_vga.toml:13:13: TOML syntax error: "),
        "{e:?}"
    );
    let e = errs(&with_line("clock_mhz", "clock_mhz = 1e999"));
    assert!(e[0].contains("TOML syntax error"), "{e:?}");

    // unterminated string at the very end; multi-byte characters count as one column
    let e = errs("[design]\nname = \"é");
    assert!(e[0].starts_with("configs/fast_vga.toml:2:"), "{e:?}");
    let e = parse_str(Path::new(PATH), "[design]\nname = \"é").unwrap_err();
    assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::Syntax);
}

#[test]
fn empty_and_neither_table() {
    let needs = "a hardware config needs a `[design]` table (with `name` and `core`) and the tables of its core (`fast`: an `[image]` table with `width` and `height`; `eventor`: `[eventor]` and `[emvs]`, both optional); a scene description needs a `[scene]` table";
    assert_eq!(
        errs(""),
        vec![format!(
            "configs/fast_vga.toml: the file is empty (no tables or fields): {needs}"
        )]
    );
    assert_eq!(
        errs("# only a comment\n\n"),
        vec![format!(
            "configs/fast_vga.toml: the file is empty (no tables or fields): {needs}"
        )]
    );
    assert_eq!(
        errs("[image]\nwidth = 640\nheight = 480\n"),
        vec![format!(
            "configs/fast_vga.toml: not a hardware config: {needs}"
        )]
    );
    // `scene` that is not a table is not a scene
    assert_eq!(
        errs("scene = 1\n"),
        vec![format!(
            "configs/fast_vga.toml: not a hardware config: {needs}"
        )]
    );
    let e = parse_str(Path::new(PATH), "").unwrap_err();
    assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::NotHardware);
}

#[test]
fn scene_files_are_detected_not_validated() {
    let scene = "[scene]\nduration_s = 2.0\nstart = 1979-05-27T07:32:00Z\n[[scene.objects]]\nkind = \"bar\"\n[anything]\nx = 1\n";
    let p = Path::new("configs/scenes/bar.toml");
    assert_eq!(
        parse_str(p, scene).unwrap(),
        ConfigFile::NonHardware {
            path: p.to_path_buf(),
            kind: "scene"
        }
    );
    let e = parse_str(p, scene).unwrap().into_hardware().unwrap_err();
    assert_eq!(
        e.to_string(),
        "configs/scenes/bar.toml: this is a `[scene]` config, not a hardware config (`[design]`)"
    );
    // an EMVS host config is not hardware either
    assert!(matches!(
        parse_str(Path::new("configs/eventor_davis.toml"), "[emvs]\ndim_z = 100\n").unwrap(),
        ConfigFile::NonHardware { kind: "emvs", .. }
    ));
    // inline scene table
    assert!(matches!(
        parse_str(p, "scene = {}\n").unwrap(),
        ConfigFile::NonHardware { .. }
    ));
}

#[test]
fn non_utf8_bytes() {
    let mut bytes = b"[design]\nname = \"".to_vec();
    bytes.extend_from_slice(&[0xff, 0xfe]);
    bytes.extend_from_slice(b"\"\n");
    let e = parse_bytes(Path::new(PATH), &bytes).unwrap_err();
    assert_eq!(
        e.to_string(),
        "configs/fast_vga.toml: the file is not valid UTF-8 text (first invalid byte at offset 17, line 2)"
    );
    assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::Utf8);

    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("bad.toml");
    std::fs::write(&f, &bytes).unwrap();
    let e = parse_file(&f).unwrap_err();
    assert!(e
        .to_string()
        .starts_with(&format!("{}: the file is not valid UTF-8", f.display())));
}

#[test]
fn parse_file_reads_and_reports_unreadable() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("fast_vga.toml");
    std::fs::write(&f, VALID).unwrap();
    let c = parse_hardware_file(&f).unwrap();
    assert_eq!(c.path, f);
    assert_eq!(c, {
        let mut expected = ok(VALID);
        expected.path = f.clone();
        expected
    });

    let missing = dir.path().join("nope.toml");
    let e = parse_file(&missing).unwrap_err();
    let s = e.to_string();
    assert!(
        s.starts_with(&format!("{}: cannot read config file: ", missing.display())),
        "{s}"
    );
    assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::Io);
    // a directory is unreadable as a file
    let e = parse_file(dir.path()).unwrap_err();
    assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::Io);
}

#[test]
fn overrides() {
    let c = ok(VALID);
    let c2 = c.with_image_size(1920, 1080).unwrap();
    assert_eq!((c2.core.as_fast().unwrap().image.width, c2.core.as_fast().unwrap().image.height), (1920, 1080));
    assert_eq!(c2.source_hash, c.source_hash);
    assert_eq!(c.with_threshold(255).unwrap().core.as_fast().unwrap().fast.threshold, 255);
    assert_eq!(c.with_threshold(1).unwrap().core.as_fast().unwrap().fast.threshold, 1);

    assert_eq!(
        c.with_threshold(300).unwrap_err().to_string(),
        "configs/fast_vga.toml: --threshold: `fast.threshold` = 300 is out of range (allowed 1..=255)"
    );
    assert_eq!(
        c.with_threshold(-5).unwrap_err().to_string(),
        "configs/fast_vga.toml: --threshold: `fast.threshold` = -5 is out of range (allowed 1..=255)"
    );
    assert_eq!(
        c.with_threshold(i64::MAX).unwrap_err().diagnostics()[0].kind,
        DiagnosticKind::OutOfRange
    );
    assert_eq!(
        c.with_image_size(5, 5000).unwrap_err().to_string(),
        "configs/fast_vga.toml: --width: `image.width` = 5 is out of range (allowed 7..=4096)\n\
         configs/fast_vga.toml: --height: `image.height` = 5000 is out of range (allowed 7..=4096)"
    );
    assert!(c.with_image_size(u32::MAX, 480).is_err());
    assert_eq!(
        c.with_int_override("--arc", "fast.arc_length", 12)
            .unwrap()
            .core
            .as_fast()
            .unwrap()
            .fast
            .arc_length,
        12
    );
    assert_eq!(
        c.with_int_override("--arc", "fast.arc_length", 13)
            .unwrap_err()
            .to_string(),
        "configs/fast_vga.toml: --arc: `fast.arc_length` = 13 is out of range (allowed 9..=12)"
    );
    assert_eq!(
        c.with_int_override("--x", "design.name", 1).unwrap_err().to_string(),
        "configs/fast_vga.toml: --x: `design.name` is not an integer field that can be overridden; \
         expected one of: image.width, image.height, fast.arc_length, fast.threshold, tessellation.tile_width, tessellation.tile_height, eventor.pe_count, eventor.mem_ports, eventor.cache_lines, brief.seed, correlator.cores, kzkt.n, kzkt.pe_count"
    );
}

#[test]
fn long_string_values_are_truncated_in_messages() {
    let long = "x".repeat(500);
    let e = errs(&with_line("width", &format!("width = \"{long}\"")));
    assert!(e[0].len() < 200, "{e:?}");
    assert!(e[0].ends_with("..."), "{e:?}");
}

#[test]
fn a_hardware_config_may_hold_an_emvs_table() {
    // The `[emvs]` table is validated by slamhdl-emvs, not here; it is
    // accepted beside the core's tables and recorded in `delegated`.
    let text = format!("{VALID}\n[emvs]\ndim_z = 100\nanything = \"goes\"\n");
    let ConfigFile::Hardware(c) = parse_str(Path::new(PATH), &text).unwrap() else {
        panic!("not a hardware config");
    };
    assert_eq!(c.delegated, ["emvs"]);
    let ConfigFile::Hardware(plain) = parse_str(Path::new(PATH), VALID).unwrap() else {
        panic!("not a hardware config");
    };
    assert!(plain.delegated.is_empty());
    assert_eq!(c.core, plain.core);
    // other unknown tables are still refused
    let e = parse_str(Path::new(PATH), &format!("{text}[orb]\n")).unwrap_err();
    assert_eq!(e.diagnostics().len(), 1, "{e}");
    assert_eq!(e.diagnostics()[0].kind, DiagnosticKind::UnknownTable);
}
