//! The options JSON (`options.rs`), the image file format and comparison
//! (`image.rs`), and the result JSON's fields (`lib.rs`).

use slamhdl_dram::{close_files, Dram, DramOptions, MemImage};

#[test]
fn options_defaults_json_and_validation() {
    let d = DramOptions::default();
    assert_eq!(
        (
            d.ports,
            d.data_width,
            d.max_burst,
            d.read_latency,
            d.write_latency
        ),
        (1, 64, 16, 40, 20)
    );
    assert_eq!(
        (
            d.max_outstanding_reads,
            d.max_outstanding_writes,
            d.block_bytes
        ),
        (8, 8, 32)
    );
    assert_eq!(d.axsize(), 3);
    // Missing fields take their defaults.
    let o = DramOptions::from_json(r#"{"ports": 4, "data_width": 128}"#).unwrap();
    assert_eq!(
        (o.ports, o.data_width, o.axsize(), o.read_latency),
        (4, 128, 4, 40)
    );
    // A round trip.
    assert_eq!(
        DramOptions::from_json(&serde_json::to_string(&o).unwrap()).unwrap(),
        o
    );
    for (json, want) in [
        (r#"{"ports": 5}"#, "ports = 5: must be 1 to 4"),
        (
            r#"{"data_width": 48}"#,
            "data_width = 48: must be 32, 64 or 128",
        ),
        (
            r#"{"data_width": 128, "block_bytes": 8}"#,
            "block_bytes = 8",
        ),
        (r#"{"block_bytes": 48}"#, "block_bytes = 48"),
        (r#"{"ar_stall_prob": 1.0}"#, "ar_stall_prob = 1"),
        (r#"{"read_extra_prob": 0.5}"#, "read_extra_max = 0"),
        (
            r#"{"max_outstanding_reads": 0}"#,
            "max_outstanding_reads = 0",
        ),
        (r#"{"nports": 2}"#, "unknown field `nports`"),
    ] {
        let e = DramOptions::from_json(json).unwrap_err().to_string();
        assert!(e.contains(want), "{json}: `{e}` should contain `{want}`");
    }
}

#[test]
fn image_format_round_trip_and_errors() {
    let text = "# an image\nbase 0x1000\nsize 0x40\n@1010 de ad\nbe ef # a comment\n\n@103f ff\n";
    let img = MemImage::parse(text, "t.hex").unwrap();
    assert_eq!((img.base, img.bytes.len()), (0x1000, 0x40));
    assert_eq!(
        img.get(0x1010..0x1014).unwrap_or_default(),
        vec![0xde, 0xad, 0xbe, 0xef]
    );
    assert_eq!(img.get_byte(0x103f), Some(0xff));
    assert_eq!(img.get_byte(0x1000), Some(0));
    let back = MemImage::parse(&img.to_text(), "back").unwrap();
    assert_eq!(back, img);
    // A header alone is an all-zero memory; zero rows are not written.
    let z = MemImage::parse("base 0\nsize 100\n", "z").unwrap();
    assert_eq!(z, MemImage::zeroed(0, 0x100));
    assert_eq!(z.to_text().lines().count(), 3);
    for (text, want) in [
        ("size 10\n", "z.hex:1: `size` must follow `base`"),
        (
            "base 0\nsize 10\n@20 00\n",
            "z.hex:3: address 0x20 outside the image",
        ),
        (
            "base 0\nsize 2\n00 11 22\n",
            "z.hex:3: byte at 0x2 beyond the image end",
        ),
        (
            "base 0\nsize 10\nabc\n",
            "z.hex:3: `abc` is not a two-digit hex byte",
        ),
        ("base 0\nsize 10\nzz\n", "`zz` is not a two-digit hex byte"),
        ("base 0\n@0 00\n", "z.hex:2: data before"),
        ("base 0\nsize 0\n", "z.hex:2: size 0x0"),
        ("# nothing\n", "no `base` and `size`"),
    ] {
        let e = MemImage::parse(text, "z.hex").unwrap_err().to_string();
        assert!(e.contains(want), "`{e}` should contain `{want}`");
    }
}

#[test]
fn first_difference_names_the_address_and_both_values() {
    let a = MemImage::zeroed(0x100, 0x20);
    let mut b = a.clone();
    assert_eq!(a.first_difference(&b), None);
    b.bytes[0x11] = 0x5a;
    b.bytes[0x18] = 1;
    let d = a.first_difference(&b).unwrap();
    assert_eq!((d.address, d.got, d.expected), (0x111, Some(0), Some(0x5a)));
    assert_eq!(
        d.to_string(),
        "first difference at address 0x111: got 0x00, expected 0x5a"
    );
    // Different sizes: the first address in one image only.
    let c = MemImage::zeroed(0x100, 0x21);
    let d = a.first_difference(&c).unwrap();
    assert_eq!((d.address, d.got, d.expected), (0x120, None, Some(0)));
    assert!(d.to_string().contains("got outside the image"));
}

#[test]
fn result_json_fields() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("dram-files");
    std::fs::create_dir_all(&dir).unwrap();
    let d = Dram::new(DramOptions::default(), MemImage::zeroed(0, 64)).unwrap();
    let mut exp = MemImage::zeroed(0, 64);
    exp.bytes[9] = 7;
    exp.save(&dir.join("exp.hex")).unwrap();
    let r = close_files(
        &d,
        Some(&dir.join("r.json")),
        Some(&dir.join("f.hex")),
        Some(&dir.join("exp.hex")),
    )
    .unwrap();
    assert!(!r.ok);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("r.json")).unwrap()).unwrap();
    assert_eq!(v["ok"], false);
    assert_eq!(v["cycles"], 0);
    assert_eq!(v["violation"], serde_json::Value::Null);
    assert_eq!(v["image"]["equal"], false);
    assert_eq!(v["image"]["first_difference"]["address"], 9);
    assert_eq!(v["image"]["first_difference"]["got"], 0);
    assert_eq!(v["image"]["first_difference"]["expected"], 7);
    assert_eq!(v["counters"]["ports"][0]["idle_cycles"], 0);
    assert_eq!(
        MemImage::load(&dir.join("f.hex")).unwrap(),
        MemImage::zeroed(0, 64)
    );
}

#[test]
fn port_signal_names_and_widths() {
    let o = DramOptions {
        data_width: 128,
        addr_width: 40,
        ..Default::default()
    };
    let s = slamhdl_dram::port_signals("dsi", &o);
    assert_eq!(s.len(), 29);
    let find = |n: &str| {
        s.iter()
            .find(|x| x.name == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    assert_eq!(find("m_axi_dsi_araddr").width, 40);
    assert_eq!(find("m_axi_dsi_rdata").width, 128);
    assert_eq!(find("m_axi_dsi_wstrb").width, 16);
    assert_eq!(find("m_axi_dsi_arready").dir, slamhdl_dram::Dir::MasterIn);
    assert_eq!(find("m_axi_dsi_bready").dir, slamhdl_dram::Dir::MasterOut);
    let ins = s
        .iter()
        .filter(|x| x.dir == slamhdl_dram::Dir::MasterIn)
        .count();
    assert_eq!(
        ins, 9,
        "arready, rdata, rresp, rlast, rvalid, awready, wready, bresp, bvalid"
    );
}

/// The `#[repr(C)]` layouts match the offsets that `slamhdl_dram.h` asserts
/// (`SLAMHDL_DRAM_ASSERT_OFFSET`).
#[test]
fn c_layout_matches_the_header() {
    use slamhdl_dram::{MasterOut, SlaveOut};
    use std::mem::{offset_of, size_of};
    let header =
        std::fs::read_to_string(slamhdl_dram::include_dir().join("slamhdl_dram.h")).unwrap();
    let mut n = 0;
    for line in header.lines() {
        let Some(rest) = line.trim().strip_prefix("SLAMHDL_DRAM_ASSERT_OFFSET(") else {
            continue;
        };
        let args: Vec<&str> = rest
            .trim_end_matches(");")
            .split(',')
            .map(str::trim)
            .collect();
        let (ty, field, off): (&str, &str, usize) = (args[0], args[1], args[2].parse().unwrap());
        let rust = match (ty, field) {
            ("slamhdl_dram_master_out", "araddr") => offset_of!(MasterOut, araddr),
            ("slamhdl_dram_master_out", "arlen") => offset_of!(MasterOut, arlen),
            ("slamhdl_dram_master_out", "arvalid") => offset_of!(MasterOut, arvalid),
            ("slamhdl_dram_master_out", "rready") => offset_of!(MasterOut, rready),
            ("slamhdl_dram_master_out", "awlen") => offset_of!(MasterOut, awlen),
            ("slamhdl_dram_master_out", "awaddr") => offset_of!(MasterOut, awaddr),
            ("slamhdl_dram_master_out", "awsize") => offset_of!(MasterOut, awsize),
            ("slamhdl_dram_master_out", "awvalid") => offset_of!(MasterOut, awvalid),
            ("slamhdl_dram_master_out", "wlast") => offset_of!(MasterOut, wlast),
            ("slamhdl_dram_master_out", "wvalid") => offset_of!(MasterOut, wvalid),
            ("slamhdl_dram_master_out", "bready") => offset_of!(MasterOut, bready),
            ("slamhdl_dram_master_out", "wdata") => offset_of!(MasterOut, wdata),
            ("slamhdl_dram_master_out", "wstrb") => offset_of!(MasterOut, wstrb),
            ("slamhdl_dram_slave_out", "arready") => offset_of!(SlaveOut, arready),
            ("slamhdl_dram_slave_out", "rlast") => offset_of!(SlaveOut, rlast),
            ("slamhdl_dram_slave_out", "awready") => offset_of!(SlaveOut, awready),
            ("slamhdl_dram_slave_out", "bresp") => offset_of!(SlaveOut, bresp),
            ("slamhdl_dram_slave_out", "rdata") => offset_of!(SlaveOut, rdata),
            other => panic!("no Rust field for {other:?}"),
        };
        assert_eq!(rust, off, "{ty}.{field}");
        n += 1;
    }
    assert_eq!(n, 18);
    assert_eq!((size_of::<MasterOut>(), size_of::<SlaveOut>()), (56, 24));
}
