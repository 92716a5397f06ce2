//! Eventor (Li et al., DAC 2022, `000_634bd837200f18e6.txt`) in RTL, bit
//! for bit as `docs/eventor-quantization.md` defines its quantized engine
//! (the golden model is `slamhdl_emvs::quantized`). One block per file:
//! `divider` (the normalisation function unit's 17-stage restoring
//! divider, [PE_Z0 4]), `pe_z0` (the canonical projection's fully
//! pipelined PE, [PE_Z0]), `pe_z0_stream` (PE_Z0 between AXI4-Streams,
//! through a skid buffer), `pe_zi` (the proportional projection's PE,
//! [PE_Zi]), `pe_array` (K of them on consecutive planes), and the
//! accelerator around them: `interface` (the top's parameters, stream beat
//! layouts and control ports), `loader` (the packet stream into Buf_H,
//! Buf_P and Buf_E), `cp` (the canonical projection controller), `pp` (the
//! proportional projection controller and data allocator), the vote
//! execute unit (`merge`: a row's votes into block updates; `cache`: the
//! coalescing cache; `rmw`: one memory port's read-modify-write, hazard
//! window and clearing; `vote_unit`: them together) and `top` (the double
//! buffers, the wiring and the counters).

pub mod axi;
pub mod cache;
pub mod cp;
pub mod divider;
pub mod interface;
pub mod loader;
pub mod merge;
pub mod pe_z0;
pub mod pe_array;
pub mod pe_z0_stream;
pub mod pe_zi;
pub mod pp;
pub mod rmw;
pub mod top;
pub mod vote_unit;
