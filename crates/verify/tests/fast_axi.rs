//! The FAST detector and tessellation behind its AXI4-Lite control
//! (`slamhdl_cores::fast::axi`, issue 14 must-show 3), a whole frame on the
//! DSL simulator, Verilator and Icarus: the parameters read, the threshold
//! written by register, `start`, `irq` awaited, the counters read (frames,
//! framing errors, tiles found, the frame's clocks), `done` cleared; the
//! corner and tile streams equal the golden model's (`slamhdl_golden`) at
//! that threshold, on crops of real images and with idle and stalls.

use slamhdl_cores::fast::axi::{build, regmap, ID_VALUE};
use slamhdl_cosim::bench::BenchOptions;
use slamhdl_cosim::control::lite::{read, write};
use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::Beat;
use slamhdl_golden::fast_stream::frame_beats;
use slamhdl_golden::pgm::GrayImage;
use slamhdl_golden::tessellation::{Grid, TileLayout, TileParams};
use slamhdl_hdl::blocks::axi_lite::OKAY;
use slamhdl_verify::control_bench::bench_three_engines;
use slamhdl_verify::dsl::TestDesign;
use slamhdl_verify::{fast_config, fast_vectors, images};

fn crop(img: &GrayImage, x0: usize, y0: usize, w: usize, h: usize) -> GrayImage {
    GrayImage::from_fn(w, h, |x, y| img.get((x0 + x).min(img.width - 1), (y0 + y).min(img.height - 1)))
}

#[test]
fn a_frame_through_the_registers_gives_the_golden_corners() {
    let (w, h, t) = (61u32, 37u32, 26u8);
    let mut cfg = fast_config(w, h);
    cfg.name = "fast_axi_t".into();
    let p = slamhdl_gen::fast_params(&cfg).expect("a FAST config");
    assert_ne!(p.threshold, t, "the register changes the threshold");
    let td = TestDesign::from_design(build(&p).unwrap_or_else(|e| panic!("{e}")));
    let spec = slamhdl_gen::axi_tb_spec(td.design.top()).expect("control ports");
    // the golden model at the register's threshold
    let mut gcfg = cfg.clone();
    gcfg.core.as_fast_mut().unwrap().fast.threshold = t;
    let map = regmap(&p);
    let off = |n: &str| map.register(n).unwrap().offset;
    let c = "s_axi_control";
    let imgs = images();
    let chosen = imgs.iter().filter(|(n, _)| n.starts_with("astronaut") || n.starts_with("camera"));
    for (k, (name, img)) in chosen.enumerate() {
        let img = crop(img, 200 + 40 * k, 220, w as usize, h as usize);
        let beats = frame_beats(&img, 0);
        let g = fast_vectors(&gcfg, &spec, &beats);
        let tiles = &g.expected[spec.out_streams.iter().position(|s| s.prefix == "m_axis_tiles").unwrap()];
        // the golden tiles with a corner (tile layout: score, x, y, found, ..)
        let grid = Grid::new(w, h, &TileParams { tile_width: 40, tile_height: 40 });
        let l = TileLayout::new(&grid);
        let found_lsb = l.score_bits + l.x_bits + l.y_bits;
        let found = tiles.iter().filter(|b| b.tdata.low_u128() >> found_lsb & 1 == 1).count();
        let corners = g.expected[spec.out_streams.iter().position(|s| s.prefix == "m_axis_corners").unwrap()]
            .iter()
            .filter(|b| b.tdata.low_u128() >> 12 & 1 == 1)
            .count();
        assert!(found > 0, "{name}: the crop has corners ({corners} pixels pass)");
        let inputs: Vec<Beat> = g.inputs[0].iter().map(|b| Beat { sideband: vec![], ..b.clone() }).collect();
        let mut s = vec![];
        s.extend(read(c, off("id"), Some(ID_VALUE), OKAY));
        s.extend(read(c, off("size"), Some(w | h << 16), OKAY));
        s.extend(read(c, off("threshold"), Some(u32::from(p.threshold)), OKAY));
        s.extend(write(c, off("threshold"), u32::from(t), OKAY));
        // the frame waits at the stream's input until start
        s.push(Step::wait(20));
        s.extend(read(c, off("status"), Some(0), OKAY));
        s.extend(write(c, off("command"), 1, OKAY));
        s.push(Step::until("irq", 1, 200 * u64::from(w * h)));
        s.extend(read(c, off("frames_done"), Some(1), OKAY));
        s.extend(read(c, off("framing_errors"), Some(0), OKAY));
        s.extend(read(c, off("tiles_found"), Some(found as u32), OKAY));
        s.extend(read(c, off("last_frame_cycles"), None, OKAY));
        s.extend(read(c, off("irq_status"), Some(1), OKAY));
        s.extend(write(c, off("irq_status"), 1, OKAY));
        s.push(Step::wait(2));
        s.push(Step::expect("irq", 0));
        s.extend(read(c, off("status"), Some(0), OKAY));
        let v = slamhdl_cosim::StreamVectors { inputs: vec![inputs], expected: g.expected.clone(), status: vec![], control: ControlScript { steps: s }, memory: None };
        for (seed, idle, stall) in [(1, 0.0, 0.0), (2, 0.3, 0.3)] {
            let o = BenchOptions { max_cycles: 400 * u64::from(w * h), ..BenchOptions::schedule(seed, idle, stall) };
            let [sim, ver, ica] = bench_three_engines(&td, &spec, &v, &o);
            assert!(sim.0.is_pass(), "{name} seed {seed}: sim: {}", sim.0);
            assert!(ver.0.is_pass(), "{name} seed {seed}: verilator: {}", ver.0);
            assert!(ica.0.is_pass(), "{name} seed {seed}: icarus: {}", ica.0);
        }
    }
}
