//! The front end's units on their own: the Hamming unit (`docs/brief.md`,
//! `slamhdl_cores::frontend::hamming`) against `u128::count_ones` of the
//! XOR for 10^5 random pairs with a random pipeline enable, every output of
//! every cycle, on the DSL simulator, Verilator and Icarus; its latency is
//! the paper's 4 cycles.

use slamhdl_cores::frontend::hamming;
use slamhdl_verify::dsl::{run_cycles, Engine};
use slamhdl_verify::frontend::hamming_design;

fn rng(seed: u64) -> impl FnMut() -> u64 {
    let mut s = seed;
    move || {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// Inputs (ce, valid, a, b) and the expected (out_valid, distance) per
/// cycle: a pipeline of LATENCY stages that advances when ce is 1.
fn rows(n: usize, seed: u64) -> (Vec<Vec<u128>>, Vec<Vec<u128>>) {
    let mut r = rng(seed);
    let mut pipe: Vec<(bool, u32)> = vec![(false, 0); hamming::LATENCY as usize];
    let (mut ins, mut exp) = (vec![], vec![]);
    for i in 0..n {
        let w = |r: &mut dyn FnMut() -> u64| (r() as u128) << 64 | r() as u128;
        let mut a = w(&mut r);
        let mut b = w(&mut r);
        // the extremes and near-equal pairs among the random ones
        match i % 7 {
            0 => b = a,
            1 => b = !a,
            2 => b = a ^ (1u128 << (r() % 128)),
            3 => (a, b) = (0, u128::MAX),
            _ => {}
        }
        let ce = !r().is_multiple_of(4);
        let valid = !r().is_multiple_of(8);
        let (v, d) = pipe[hamming::LATENCY as usize - 1];
        exp.push(vec![v as u128, if v { d as u128 } else { 0 }]);
        ins.push(vec![ce as u128, valid as u128, a, b]);
        if ce {
            pipe.rotate_right(1);
            pipe[0] = (valid, (a ^ b).count_ones());
        }
    }
    (ins, exp)
}

#[test]
fn hamming_equals_count_ones_on_three_engines() {
    let td = hamming_design();
    assert_eq!(hamming::LATENCY, 4, "the paper's latency");
    let (ins, exp) = rows(100_000, 12);
    for engine in [Engine::Dsl, Engine::Verilator, Engine::Icarus] {
        let n = run_cycles(&td, engine, "hamming", &ins, &exp);
        assert_eq!(n, 200_000, "{engine:?}");
    }
}
