//! # slamhdl-hdl: the embedded hardware description language of slamhdl
//!
//! The layers, each in its own module:
//!
//! 1. **Describe** ([`value`], [`bitops`], [`module`], [`control`],
//!    [`blocks`]): Rust code builds typed
//!    values ([`Val`]) with fixed-point aware operators that always widen, and
//!    connects them to signals, registers, memories and submodules through a
//!    [`ModuleBuilder`]. Narrowing is only possible through a named operation
//!    ([`Val::quantize`] with a [`Round`] and an [`Overflow`] mode, or an
//!    explicit bit slice); an assignment that would lose range or precision is
//!    an elaboration error that names the line of Rust that made it.
//!    Conditional next values (`when` / `switch`) are described in program
//!    order and lowered to muxes ([`control`]).
//! 2. **IR** ([`ir`]): plain bit vectors and a small set of primitive
//!    operators with strict width rules.
//! 3. **Checks** ([`checks`]): widths, drivers, combinational loops, names.
//! 4. **Back ends**: the Verilog-2005 emitter ([`verilog`]) and a
//!    cycle-accurate two-state simulator ([`sim`]) over the same IR.

pub mod bitops;
pub mod bits;
pub mod checks;
pub mod control;
pub mod error;
pub mod ir;
pub mod loc;
pub mod blocks;
pub mod module;
mod lower;
mod procedural;
pub mod sim;
pub mod ty;
pub mod value;
pub mod verilog;

pub use bits::Bits;
pub use error::{Diagnostic, ElabError};
pub use module::{Inst, Mem, MemPortRef, ModuleBuilder, Reg, Sig, WriteAccess};
pub use ty::{Overflow, Round, Ty, MAX_WIDTH};
pub use bitops::{Encoded, Priority};
pub use control::{Switch, When};
pub use value::{mux, Val};
