//! The `P - K Z K^T` array in Yosys `synth_xilinx -family xc7` (the flow of
//! `slamhdl report`): `P` in block RAM (not in LUTs), four DSP48E1 per PE
//! (two multipliers of two each), no latch, no combinational loop (the
//! depth analysis fails on one). On a small array, for CI's time; the
//! shipped 4-PE config's counts are `slamhdl report configs/ekf_n20.toml`'s
//! (`docs/kzkt.md`).

use slamhdl_hdl::blocks::fp32_mul::FpMode;
use slamhdl_verify::kzkt::{design, params};

#[test]
fn a_two_pe_array_maps_p_to_block_ram_and_its_products_to_dsp48e1() {
    let p = params(61, 2, FpMode::FlushToZero, true);
    let r = slamhdl_verify::dsl::yosys(&design(&p));
    println!("{r:?}");
    assert_eq!(r.dsp48e1, 4 * p.pe_count, "two multipliers of two DSP48E1 per PE");
    assert_eq!(r.latches, 0);
    // two banks of 61 x 31 = 1891 words of 32 bits: at least 4 RAMB18 each
    assert!(r.bram36_equiv >= p.p_ramb36(), "P is in block RAM: {} RAMB36 for at least {}", r.bram36_equiv, p.p_ramb36());
    assert!(r.bram36_equiv <= 2.0 * p.p_ramb36(), "{}", r.bram36_equiv);
    assert!(r.lut_total < 6_000, "{} LUT", r.lut_total);
}
