//! The AXI4 master bundle: its exact port names and widths, its record in
//! the IR, the fixed values it drives, and the errors of the bundle and the
//! adapter (bad widths and parameters, streams of the wrong layout) at the
//! caller's line.

use slamhdl_hdl::blocks::axi::{axi_master, AxiConfig};
use slamhdl_hdl::blocks::axi_adapter::{axi_adapter_master, AdapterConfig};
use slamhdl_hdl::blocks::mem_req::{req_fields, write_data_fields, MemConfig, MemRequests};
use slamhdl_hdl::blocks::stream::{stream_in, Field, Stream};
use slamhdl_hdl::ir::{AxiInfo, Design};
use slamhdl_hdl::sim::Sim;
use slamhdl_hdl::{ModuleBuilder, Ty, Val};

fn errors_of(m: ModuleBuilder) -> Vec<String> {
    match m.finish() {
        Ok(_) => vec![],
        Err(e) => e.diagnostics.iter().map(|d| d.to_string()).collect(),
    }
}

/// A stream of the fields `fields` from the input ports `<name>_valid` and
/// `<name>_<field>`, its ready on the output `<name>_ready` (plain ports: a
/// 128-bit beat does not fit a 128-bit `tdata` with its other fields).
fn plain_in(m: &mut ModuleBuilder, name: &str, fields: &[Field]) -> Stream {
    let valid = m.input(&format!("{name}_valid"), Ty::bit());
    let vals: Vec<(String, Val)> = fields.iter().map(|f| (f.name.clone(), m.input(&format!("{name}_{}", f.name), f.ty))).collect();
    let named: Vec<(&str, Val)> = vals.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
    let (s, ready) = Stream::new(m, name, &valid, &named, None, None);
    m.output_val(&format!("{name}_ready_o"), &ready);
    s
}

/// `s` out of the output ports `<name>_valid`, `<name>_<field>`, `<name>_last`;
/// its ready from the input `<name>_ready`.
fn plain_out(m: &mut ModuleBuilder, name: &str, s: Stream) {
    m.output_val(&format!("{name}_valid"), &s.valid);
    for (n, v) in &s.fields {
        m.output_val(&format!("{name}_{n}"), v);
    }
    if let Some(l) = &s.last {
        m.output_val(&format!("{name}_last"), l);
    }
    let r = m.input(&format!("{name}_ready"), Ty::bit());
    s.set_ready(m, &r);
}

/// A top with the adapter `mem` of `cfg`, the request form on plain ports.
fn adapter_top(cfg: &AdapterConfig) -> ModuleBuilder {
    let mut m = ModuleBuilder::new("axi_top");
    let mc = cfg.mem;
    let req = MemRequests {
        read_req: plain_in(&mut m, "rd_req", &req_fields(&mc)),
        write_req: plain_in(&mut m, "wr_req", &req_fields(&mc)),
        write_data: plain_in(&mut m, "wr_data", &write_data_fields(&mc)),
    };
    let resp = axi_adapter_master(&mut m, "mem", cfg, req);
    plain_out(&mut m, "rd_data", resp.read_data);
    plain_out(&mut m, "wr_resp", resp.write_resp);
    m
}

fn design(cfg: &AdapterConfig) -> Design {
    let d = adapter_top(cfg).finish().unwrap_or_else(|e| panic!("{e}"));
    assert!(d.warnings.is_empty(), "{:?}", d.warnings);
    d
}

#[test]
fn the_bundle_has_exactly_the_ip_integrator_names_and_is_recorded() {
    for (aw, dw) in [(32, 64), (40, 128), (32, 32)] {
        let cfg = AdapterConfig { mem: MemConfig { addr_width: aw, data_width: dw, len_bits: 8 }, ..Default::default() };
        let d = design(&cfg);
        let top = d.top();
        let axi: Vec<(String, u32, bool)> = top
            .ports
            .iter()
            .map(|&p| top.signal(p))
            .filter(|s| s.name.starts_with("m_axi_"))
            .map(|s| (s.name.trim_start_matches("m_axi_mem_").to_string(), s.ty.width, s.output))
            .collect();
        let want: Vec<(String, u32, bool)> = [
            ("araddr", aw, true),
            ("arlen", 8, true),
            ("arsize", 3, true),
            ("arburst", 2, true),
            ("arcache", 4, true),
            ("arprot", 3, true),
            ("arvalid", 1, true),
            ("arready", 1, false),
            ("rdata", dw, false),
            ("rresp", 2, false),
            ("rlast", 1, false),
            ("rvalid", 1, false),
            ("rready", 1, true),
            ("awaddr", aw, true),
            ("awlen", 8, true),
            ("awsize", 3, true),
            ("awburst", 2, true),
            ("awcache", 4, true),
            ("awprot", 3, true),
            ("awvalid", 1, true),
            ("awready", 1, false),
            ("wdata", dw, true),
            ("wstrb", dw / 8, true),
            ("wlast", 1, true),
            ("wvalid", 1, true),
            ("wready", 1, false),
            ("bresp", 2, false),
            ("bvalid", 1, false),
            ("bready", 1, true),
        ]
        .iter()
        .map(|(n, w, o)| (n.to_string(), *w, *o))
        .collect();
        assert_eq!(axi, want);
        assert_eq!(
            top.axi_masters,
            vec![AxiInfo { name: "mem".into(), prefix: "m_axi_mem_".into(), addr_width: aw, data_width: dw }]
        );
        // the fixed values, in every cycle, whatever the inputs
        let mut sim = Sim::new(&d).unwrap();
        let size = (dw / 8).trailing_zeros() as u128;
        for c in 0..4 {
            sim.set_by_name("aresetn", (c > 0) as u128).unwrap();
            for x in ["ar", "aw"] {
                let g = |sim: &mut Sim, s: &str| sim.get_by_name(&format!("m_axi_mem_{x}{s}")).unwrap();
                assert_eq!([g(&mut sim, "size"), g(&mut sim, "burst"), g(&mut sim, "cache"), g(&mut sim, "prot")], [size, 1, 3, 0]);
            }
            sim.step();
        }
    }
}

#[test]
fn bad_widths_and_parameters_are_errors_at_the_callers_line() {
    let mut m = ModuleBuilder::new("bad_axi");
    let b = axi_master(&mut m, "x", &AxiConfig { addr_width: 32, data_width: 48 }); let line = line!();
    drop(b);
    let errs = errors_of(m);
    assert!(errs.iter().any(|e| e.contains("data width 48") && e.contains(&format!("elab_axi.rs:{line}:"))), "{errs:?}");

    for (cfg, what) in [
        (AdapterConfig { max_burst: 17, ..Default::default() }, "max_burst 17"),
        (AdapterConfig { max_burst: 0, ..Default::default() }, "max_burst 0"),
        (AdapterConfig { max_outstanding: 0, ..Default::default() }, "max_outstanding 0"),
        (AdapterConfig { mem: MemConfig { addr_width: 11, ..Default::default() }, ..Default::default() }, "address width 11"),
        (AdapterConfig { mem: MemConfig { len_bits: 0, ..Default::default() }, ..Default::default() }, "length bits 0"),
    ] {
        let errs = errors_of(adapter_top(&cfg));
        assert!(errs.iter().any(|e| e.contains(what)), "{what}: {errs:?}");
    }
}

#[test]
fn a_request_stream_of_another_layout_is_an_error_at_the_callers_line() {
    let cfg = AdapterConfig::default();
    let mut m = ModuleBuilder::new("bad_req");
    let mc = cfg.mem;
    let wide = [Field::new("addr", Ty::u(33)), Field::new("len", Ty::u(8))];
    let req = MemRequests {
        read_req: stream_in(&mut m, "rd_req", &wide, false, false).into_stream(),
        write_req: stream_in(&mut m, "wr_req", &req_fields(&mc), false, false).into_stream(),
        write_data: stream_in(&mut m, "wr_data", &write_data_fields(&mc), false, true).into_stream(),
    };
    let resp = axi_adapter_master(&mut m, "mem", &cfg, req); let line = line!();
    drop(resp);
    let errs = errors_of(m);
    let at = format!("elab_axi.rs:{line}:");
    assert!(errs.iter().any(|e| e.contains("read request") && e.contains("`addr`") && e.contains(&at)), "{errs:?}");
    assert!(errs.iter().any(|e| e.contains("write data") && e.contains("no `last`") && e.contains(&at)), "{errs:?}");
}
