//! The Hamming unit (`<name>_hamming`), Piat et al. 2018, section 6.3,
//! equations 9 and 10: `a XOR b`, then the population count of 6-bit
//! chunks (a 6-input function per output bit: three LUT6 per chunk) and a
//! pipelined adder tree, two levels per stage
//! ([`slamhdl_hdl::blocks::popcount`]). For 128 bits: 22 chunks, five adder
//! levels, [`LATENCY`] = 4 stages, as the paper's 4 cycles. The distance is
//! exact: 0 ..= 128 in 8 bits.

use slamhdl_hdl::blocks::pipe::Pipe;
use slamhdl_hdl::blocks::popcount::{latency, popcount};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{ElabError, ModuleBuilder, Ty};

/// Adder levels per register stage of the tree.
pub const LEVELS_PER_STAGE: u32 = 2;

/// Bits of the operands.
pub const BITS: u32 = 128;

/// Register stages from the operands to the distance.
pub const LATENCY: u32 = 4;

/// Bits of the distance (0 ..= 128).
pub const DISTANCE_BITS: u32 = 8;

/// The Hamming unit on `BITS`-bit operands `a`, `b`: output `distance`.
pub fn build(prefix: &str) -> Result<Design, ElabError> {
    debug_assert_eq!(latency(BITS, LEVELS_PER_STAGE), LATENCY);
    let mut m = ModuleBuilder::new(&format!("{prefix}_hamming"));
    m.set_doc("Hamming distance of two 128-bit descriptors: XOR, 6-bit LUT popcounts, a pipelined adder tree (latency 4).");
    m.set_latency(LATENCY);
    let ce = m.input("ce", Ty::bit());
    let a = m.input("a", Ty::u(BITS));
    let b = m.input("b", Ty::u(BITS));
    let mut p = Pipe::new("ham", &ce);
    let x = m.name("diff", &(&a ^ &b));
    let x0 = p.at(&x, 0);
    let d = popcount(&mut m, &mut p, "ones", &x0, LEVELS_PER_STAGE);
    debug_assert_eq!(d.stage, LATENCY);
    debug_assert_eq!(d.v.width(), DISTANCE_BITS);
    m.output_val("distance", &d.v);
    m.finish()
}
