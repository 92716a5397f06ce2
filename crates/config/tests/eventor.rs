//! The Eventor core's table `[eventor]`: K (`pe_count`) and the vote
//! execute unit's `mem_ports`, `cache_lines` and `brick`, their defaults and
//! allowed values, the tables an `eventor` config may hold, and the shipped
//! configs.

use std::path::Path;

use slamhdl_config::{parse_file, parse_str, ConfigFile, CoreKind, EventorConfig, HardwareConfig};

const HEAD: &str = "[design]\nname = \"ev\"\ncore = \"eventor\"\nclock_mhz = 130\n";

fn ok(text: &str) -> HardwareConfig {
    match parse_str(Path::new("configs/x.toml"), text).unwrap_or_else(|e| panic!("{e}")) {
        ConfigFile::Hardware(c) => c,
        other => panic!("{other:?}"),
    }
}

fn errs(text: &str) -> Vec<String> {
    parse_str(Path::new("configs/x.toml"), text).unwrap_err().to_string().lines().map(str::to_string).collect()
}

#[test]
fn pe_count_defaults_to_8() {
    let c = ok(HEAD);
    assert_eq!(c.core.kind(), CoreKind::Eventor);
    assert_eq!(c.core.as_eventor(), Some(&EventorConfig { pe_count: 8, mem_ports: 4, cache_lines: 4096, brick: [2, 2, 4], clear: "full" }));
    assert!(c.core.as_fast().is_none());
    assert_eq!(c.clock_mhz, 130.0);
    assert_eq!(ok(&format!("{HEAD}[eventor]\n")).core.as_eventor().unwrap().pe_count, 8);
    assert_eq!(ok(&format!("{HEAD}[eventor]\npe_count = 25\n")).core.as_eventor().unwrap().pe_count, 25);
    for k in [1, 32] {
        assert_eq!(ok(&format!("{HEAD}[eventor]\npe_count = {k}\n")).core.as_eventor().unwrap().pe_count, k);
    }
}

#[test]
fn pe_count_out_of_range_or_of_the_wrong_type() {
    for k in [0, 33, -1] {
        assert_eq!(
            errs(&format!("{HEAD}[eventor]\npe_count = {k}\n")),
            [format!("configs/x.toml:6:12: field `eventor.pe_count` = {k} is out of range (allowed 1..=32)")]
        );
    }
    assert_eq!(
        errs(&format!("{HEAD}[eventor]\npe_count = 8.0\n")),
        ["configs/x.toml:6:12: field `eventor.pe_count` must be an integer in 1..=32, found float 8.0"]
    );
    assert_eq!(
        errs(&format!("{HEAD}[eventor]\npe_cont = 8\n")),
        ["configs/x.toml:6:1: unknown field `eventor.pe_cont`; expected one of: pe_count, mem_ports, cache_lines, brick, clear"]
    );
    assert_eq!(errs(&format!("eventor = 8\n{HEAD}")), ["configs/x.toml:1:11: `eventor` must be a table (`[eventor]`), found integer 8"]);
}

#[test]
fn an_eventor_config_holds_only_its_tables_and_emvs() {
    let c = ok(&format!("{HEAD}[eventor]\npe_count = 4\n[emvs]\ndim_z = 50\n"));
    assert_eq!(c.delegated, ["emvs"]);
    assert!(c.text.contains("dim_z = 50"), "the text is kept for the [emvs] reader");
    assert_eq!(
        errs(&format!("{HEAD}[image]\nwidth = 240\nheight = 180\n")),
        ["configs/x.toml:5:2: table `[image]` applies only to design.core = \"fast\" or design.core = \"slam_frontend\", but design.core = \"eventor\""]
    );
    assert_eq!(
        errs(&format!("{HEAD}[fast]\nthreshold = 20\n")),
        ["configs/x.toml:5:2: table `[fast]` applies only to design.core = \"fast\" or design.core = \"slam_frontend\", but design.core = \"eventor\""]
    );
    let fast = "[design]\nname = \"f\"\ncore = \"fast\"\n[image]\nwidth = 64\nheight = 48\n[eventor]\npe_count = 8\n";
    assert_eq!(
        errs(fast),
        ["configs/x.toml:7:2: table `[eventor]` applies only to design.core = \"eventor\", but design.core = \"fast\""]
    );
    // an unknown core: the tables present are still checked
    assert_eq!(
        errs("[design]\nname = \"e\"\ncore = \"evntor\"\n[eventor]\npe_count = 40\n"),
        [
            "configs/x.toml:3:8: field `design.core` = \"evntor\" is not allowed (allowed one of: \"fast\", \"eventor\", \"slam_frontend\", \"kzkt\")",
            "configs/x.toml:5:12: field `eventor.pe_count` = 40 is out of range (allowed 1..=32)",
        ]
    );
}

#[test]
fn the_vote_unit_fields_and_their_defaults() {
    let e = |body: &str| *ok(&format!("{HEAD}[eventor]\n{body}")).core.as_eventor().unwrap();
    assert_eq!(e(""), EventorConfig::default());
    assert_eq!((e("").mem_ports, e("").cache_lines, e("").brick), (4, 4096, [2, 2, 4]));
    let c = e("mem_ports = 1\ncache_lines = 64\nbrick = [1, 1, 16]\n");
    assert_eq!((c.pe_count, c.mem_ports, c.cache_lines, c.brick), (8, 1, 64, [1, 1, 16]));
    assert_eq!(e("cache_lines = 16384\nbrick = [16, 1, 1]\n").cache_lines, 16384);
    assert_eq!(e("brick = [4, 4, 1]\n").brick, [4, 4, 1]);
    for b in [[1, 2, 8], [8, 2, 1], [2, 8, 1]] {
        assert_eq!(e(&format!("brick = [{}, {}, {}]\n", b[0], b[1], b[2])).brick, b);
    }
    assert_eq!(e("").clear, "full");
    assert_eq!(e("clear = \"map\"\n").clear, "map");
    assert_eq!(e("clear = \"full\"\n").clear, "full");
}

#[test]
fn clear_is_full_or_map() {
    let bad = |body: &str| errs(&format!("{HEAD}[eventor]\n{body}"));
    let got = bad("clear = \"zero\"\n");
    assert_eq!(got.len(), 1);
    assert!(got[0].contains("eventor.clear") && got[0].contains("\"full\"") && got[0].contains("\"map\""), "{got:?}");
    assert_eq!(bad("clear = 1\n").len(), 1);
    let md = slamhdl_config::schema::schema_markdown();
    assert!(md.contains("| `eventor.clear` | string | `\"full\"` |"), "{md}");
}

#[test]
fn the_vote_unit_fields_refuse_bad_values_at_the_field() {
    let bad = |body: &str| errs(&format!("{HEAD}[eventor]\n{body}"));
    for p in [0, 5, -1] {
        assert_eq!(
            bad(&format!("mem_ports = {p}\n")),
            [format!("configs/x.toml:6:13: field `eventor.mem_ports` = {p} is out of range (allowed 1..=4)")]
        );
    }
    for n in [32, 32768, 0] {
        assert_eq!(
            bad(&format!("cache_lines = {n}\n")),
            [format!(
                "configs/x.toml:6:15: field `eventor.cache_lines` = {n} is out of range (allowed a power of two in 64..=16384)"
            )]
        );
    }
    assert_eq!(
        bad("cache_lines = 3000\n"),
        ["configs/x.toml:6:15: field `eventor.cache_lines` = 3000 is not allowed (a power of two in 64..=16384)"]
    );
    assert_eq!(
        bad("cache_lines = \"4096\"\n"),
        ["configs/x.toml:6:15: field `eventor.cache_lines` must be an integer, a power of two in 64..=16384, found string \"4096\""]
    );
    let allowed = "3 powers of two in 1..=16 whose product is 16";
    for b in ["[2, 2, 2]", "[3, 1, 16]", "[0, 4, 4]", "[1, 1, 32]", "[-2, -2, 4]", "[2, 2]", "[2, 2, 2, 2]"] {
        assert_eq!(
            bad(&format!("brick = {b}\n")),
            [format!("configs/x.toml:6:9: field `eventor.brick` = {b} is not allowed ({allowed})")]
        );
    }
    assert_eq!(
        bad("brick = [2, 2.0, 4]\n"),
        ["configs/x.toml:6:13: field `eventor.brick[1]` must be an integer, found float 2.0"]
    );
    assert_eq!(
        bad("brick = 16\n"),
        [format!("configs/x.toml:6:9: field `eventor.brick` must be an array of 3 integers ({allowed}), found integer 16")]
    );
    // every bad field is reported
    assert_eq!(bad("mem_ports = 9\ncache_lines = 100\nbrick = [4, 4, 4]\n").len(), 3);
}

#[test]
fn the_vote_unit_fields_are_in_the_schema() {
    use slamhdl_config::schema::{FieldSpec, EVENTOR_BRICK, EVENTOR_CACHE_LINES};
    assert_eq!(FieldSpec::IntArray(&EVENTOR_BRICK).default_str(), "[2, 2, 4]");
    assert_eq!(FieldSpec::IntArray(&EVENTOR_BRICK).type_name(), "array of integers");
    assert!(EVENTOR_BRICK.allows(&[2, 2, 4]) && !EVENTOR_BRICK.allows(&[2, 2, 4, 1]) && !EVENTOR_BRICK.allows(&[i64::MAX, 2, 2]));
    assert!(EVENTOR_CACHE_LINES.allows(64) && !EVENTOR_CACHE_LINES.allows(96) && !EVENTOR_CACHE_LINES.allows(32768));
    let md = slamhdl_config::schema::schema_markdown();
    assert!(md.contains("| `eventor.brick` | array of integers | `[2, 2, 4]` | 3 powers of two in `1..=16` whose product is 16 |"), "{md}");
    assert!(md.contains("| `eventor.cache_lines` | integer | `4096` | a power of two in `64..=16384` |"), "{md}");
}

#[test]
fn cache_lines_and_mem_ports_can_be_overridden_within_their_values() {
    let c = ok(HEAD);
    let o = c.with_int_overrides(&[("--mem-ports", "eventor.mem_ports", 2), ("--cache-lines", "eventor.cache_lines", 128)]).unwrap();
    assert_eq!((o.core.as_eventor().unwrap().mem_ports, o.core.as_eventor().unwrap().cache_lines), (2, 128));
    assert_eq!(
        c.with_int_override("--cache-lines", "eventor.cache_lines", 100).unwrap_err().to_string(),
        "configs/x.toml: --cache-lines: `eventor.cache_lines` = 100 is not allowed (a power of two in 64..=16384)"
    );
    assert_eq!(
        c.with_int_override("--cache-lines", "eventor.cache_lines", 1 << 20).unwrap_err().to_string(),
        "configs/x.toml: --cache-lines: `eventor.cache_lines` = 1048576 is out of range (allowed a power of two in 64..=16384)"
    );
}

#[test]
fn pe_count_can_be_overridden_within_its_range() {
    let c = ok(HEAD);
    assert_eq!(c.with_int_override("--pe-count", "eventor.pe_count", 16).unwrap().core.as_eventor().unwrap().pe_count, 16);
    assert_eq!(
        c.with_int_override("--pe-count", "eventor.pe_count", 33).unwrap_err().to_string(),
        "configs/x.toml: --pe-count: `eventor.pe_count` = 33 is out of range (allowed 1..=32)"
    );
    assert_eq!(
        c.with_threshold(20).unwrap_err().to_string(),
        "configs/x.toml: --threshold: `fast.threshold` is not a field of core `eventor`"
    );
}

#[test]
fn the_shipped_eventor_configs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    for (file, name, k) in [("eventor_davis.toml", "eventor_davis", 8), ("eventor_davis_fast.toml", "eventor_davis_fast", 20)] {
        let ConfigFile::Hardware(c) = parse_file(&root.join(file)).unwrap_or_else(|e| panic!("{e}")) else {
            panic!("{file} is not a hardware config");
        };
        assert_eq!((c.name.as_str(), c.core.as_eventor().map(|e| e.pe_count), c.clock_mhz), (name, Some(k), 130.0));
        assert_eq!(c.delegated, ["emvs"], "{file}");
    }
}
