//! The Eventor core's table `[eventor]`: K (`pe_count`), its default and
//! range, the tables an `eventor` config may hold, and the shipped configs.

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
    assert_eq!(c.core.as_eventor(), Some(&EventorConfig { pe_count: 8 }));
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
        ["configs/x.toml:6:1: unknown field `eventor.pe_cont`; expected one of: pe_count"]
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
        ["configs/x.toml:5:2: table `[image]` applies only to design.core = \"fast\", but design.core = \"eventor\""]
    );
    assert_eq!(
        errs(&format!("{HEAD}[fast]\nthreshold = 20\n")),
        ["configs/x.toml:5:2: table `[fast]` applies only to design.core = \"fast\", but design.core = \"eventor\""]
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
            "configs/x.toml:3:8: field `design.core` = \"evntor\" is not allowed (allowed one of: \"fast\", \"eventor\")",
            "configs/x.toml:5:12: field `eventor.pe_count` = 40 is out of range (allowed 1..=32)",
        ]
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
    for (file, name, k) in [("eventor_davis.toml", "eventor_davis", 8), ("eventor_davis_fast.toml", "eventor_davis_fast", 25)] {
        let ConfigFile::Hardware(c) = parse_file(&root.join(file)).unwrap_or_else(|e| panic!("{e}")) else {
            panic!("{file} is not a hardware config");
        };
        assert_eq!((c.name.as_str(), c.core.as_eventor().map(|e| e.pe_count), c.clock_mhz), (name, Some(k), 130.0));
        assert_eq!(c.delegated, ["emvs"], "{file}");
    }
}
