//! A cycle-accurate, two-state simulator over the IR.
//!
//! It is the reference the Verilog is co-simulated against: for the same IR it
//! must agree bit for bit with Verilator running the emitted Verilog, cycle by
//! cycle. It implements the semantics documented in [`crate::ir`] exactly:
//! every operator wraps modulo `2^width` of its node, `Mul` is the exact
//! product (`wa + wb` bits) of operands of one signedness, `Ext` zero- or
//! sign-extends by the operand's signedness, `Slice(a, lo)` takes the node's
//! width of bits from `lo`, `Concat` is most significant part first,
//! comparisons are signed iff their operands are, `Cast` keeps the bits and
//! `Mux(sel, a, b)` is `sel ? a : b`.
//!
//! # Memory words beyond the depth
//!
//! **A memory has `2^addr_width` words, whatever its declared depth**: the
//! words at addresses `>= depth` exist, hold what was written there and read
//! back like any other (zero or their ROM contents at the start). The Verilog
//! emitter declares the same array (`reg [..] mem [0:2^addr_width - 1]`), so
//! the two agree on every address with no guard logic in front of the block
//! RAM; a design that never uses those addresses is unaffected.
//!
//! # Values
//!
//! Values of up to 128 bits are stored as `u128` *raw bits* masked to the
//! width: bits at and above the width are always zero, whatever the
//! signedness. A signed `s8` holding -1 is stored as `0xff`. [`Sim::set`]
//! masks what it is given (so `set(p, -1i128 as u128)` stores all ones);
//! [`Sim::get`] returns raw bits and [`Sim::get_signed`] sign-extends them.
//!
//! Values of any width up to [`crate::ir::BitTy::MAX_WIDTH`] are simulated:
//! a wider value takes `ceil(w / 128)` consecutive `u128` slots (the same
//! masking), the operators that touch one run on `u64` limbs (`sim/wide.rs`),
//! a wide register is one update per slot and a wide memory one memory per
//! slot of its word. The [`Bits`] accessors ([`Sim::set_bits`],
//! [`Sim::get_bits`], [`Sim::peek_bits`], [`Sim::mem_read_bits`],
//! [`Sim::mem_write_bits`]) take and return values of any width; the `u128`
//! ones panic (`set`, `get`) or return [`SimError::TooWide`] on anything
//! wider than 128 bits. Designs of at most 128 bits run the single-slot
//! program exactly as before.
//!
//! # Two states and initial values
//!
//! There are no X or Z values. At construction every input (resets included),
//! every register — also those with a reset value — and every memory read
//! data register is 0, and every memory holds its `init` contents, or zeros.
//! Verilator must therefore be run with zero initialisation (`--x-assign 0
//! --x-initial 0`, or the default `--x-initial unique` with the run-time
//! `+verilator+rand+reset+0`), and the emitter must not give registers
//! `initial` values, for the two to agree before the first reset. A design
//! must not depend on this: a register holds its reset value only after a
//! clock edge with its reset asserted. Since the resets start at 0 (asserted),
//! the first [`Sim::step`] resets every register with a reset value unless the
//! test has raised the reset first.
//!
//! # Clocks and resets
//!
//! [`Sim::step`] is one rising edge of *every* clock at once: the domains of
//! the IR are all stepped together (there is no relative clock frequency yet).
//! Clocks are therefore not ports of the simulator. Each reset named by a
//! domain of the top module ([`crate::ir::Domain::reset_n`], synchronous and
//! active low) is a one-bit input port of that name, shared by the domains
//! that name it; a child module's domain `i` uses the reset of the parent's
//! domain `inst.domains[i]`.
//!
//! On an edge, everything is computed from the settled values *before* the
//! edge, and only then updated: a register loads its reset value if it has one
//! and its domain's reset is 0 (reset has priority over enable), else its next
//! value if its enable is 1 or it has none, else keeps its value; a read port
//! with enable 1 loads the addressed word as it was before the edge
//! (read-first: a read of the address written in the same cycle returns the
//! old word) and otherwise keeps its data; then the write ports with enable 1
//! store their data (only the byte lanes whose strobe bit is 1, with
//! byte-write enables), in order (the last of several writes to one address
//! wins: a collision that [`crate::ir::ReadPort`] documents as undefined in
//! hardware); the write of a write-first read-write port also sets the lanes
//! it writes in its port's read data. A latency-2 read is the read followed
//! by an ordinary register. Register-to-register transfers are race-free. Memory read ports and
//! memory contents are not affected by resets.
//!
//! # Hierarchy
//!
//! The design is flattened from [`Design::top`]: an instance of
//! `design.modules[inst.module]` is expanded in place, its inputs driven by
//! the parent's expressions and its outputs driving the parent's
//! instance-output signals. Signals and memories are named hierarchically for
//! [`Sim::peek`] and [`Sim::mem_read`]: `signal` in the top, `inst.signal` in
//! an instance `inst` of the top, `inst.sub.signal` deeper down.
//!
//! # Speed
//!
//! The flattened design is compiled into a flat program (`sim/program.rs`):
//! a `Vec` of a small `Copy` enum of instructions (32 bytes each), one per
//! operator node, holding the destination and operand slot indices as `u32`
//! and the precomputed mask of the destination width; they run in dependency
//! order over one `Vec<u128>` of slots. `Sig`, wires, casts, zero extensions
//! and port connections cost nothing (they reuse the slot of their source),
//! constants are preloaded slots. [`Sim::get`] and [`Sim::step`] run the
//! program once if an input or the state changed since the last run, so a
//! testbench that sets inputs, reads outputs and steps runs it once per
//! cycle. A step allocates nothing.

mod compile;
pub mod vcd;
pub(crate) mod program;
mod wide;

pub use crate::bits::Bits;
use crate::error::{Diagnostic, ElabError};
use crate::ir::{BitTy, Design};
use compile::mask;
use program::{Instr, MemState, ReadUpd, RegUpd, WriteUpd, NONE};
use wide::{slots_of, WideBuf, WideInstr};
use std::collections::HashMap;

/// Why a simulator could not be built, or a name not found.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SimError {
    /// The design fails the structural checks (widths and drivers, see
    /// [`crate::checks`]) that the simulator relies on.
    #[error("the design cannot be simulated:\n{0}")]
    Invalid(ElabError),
    /// A combinational loop, as hierarchical signal names in dependency
    /// order: each depends combinationally on the next, the last on the first.
    #[error("combinational loop: {} -> {}", .0.join(" -> "), .0.first().map(String::as_str).unwrap_or(""))]
    CombLoop(Vec<String>),
    /// A problem of the hierarchy found while flattening (normally caught by
    /// the checks first).
    #[error("{0}")]
    Structure(String),
    /// No top-level port of that name.
    #[error("no top-level port named `{0}`")]
    UnknownPort(String),
    /// The port exists but is an output.
    #[error("port `{0}` is an output and cannot be set")]
    NotAnInput(String),
    /// No signal of that hierarchical name.
    #[error("no signal named `{0}`")]
    UnknownSignal(String),
    /// No memory of that hierarchical name.
    #[error("no memory named `{0}`")]
    UnknownMemory(String),
    /// A `u128` accessor used on a port, signal or memory wider than 128
    /// bits: use the [`Bits`] accessor ([`Sim::get_bits`], ...).
    #[error("`{name}` is {width} bits wide; use the Bits accessor (set_bits, get_bits, peek_bits, mem_read_bits, mem_write_bits)")]
    TooWide {
        /// Port, signal or memory name.
        name: String,
        /// Its width.
        width: u32,
    },
    /// A memory access beyond the memory's depth.
    #[error("address {addr} is out of range of memory `{name}` ({depth} words)")]
    AddressOutOfRange {
        /// Hierarchical memory name.
        name: String,
        /// The address.
        addr: u64,
        /// The memory's depth.
        depth: u64,
    },
}

/// A top-level port of a [`Sim`]: a cheap handle for [`Sim::set`] and
/// [`Sim::get`], valid only for the simulator that returned it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PortId {
    pub(crate) slot: u32,
    pub(crate) width: u32,
    pub(crate) signed: bool,
    pub(crate) input: bool,
}

impl PortId {
    /// Width in bits.
    pub fn width(&self) -> u32 {
        self.width
    }
    /// Whether the port is signed.
    pub fn signed(&self) -> bool {
        self.signed
    }
    /// Width and signedness.
    pub fn ty(&self) -> BitTy {
        BitTy { width: self.width, signed: self.signed }
    }
    /// Whether it is an input (settable) port; resets are inputs.
    pub fn is_input(&self) -> bool {
        self.input
    }
}

/// The simulator of one design. See the [module documentation](self).
#[derive(Clone, Debug)]
pub struct Sim {
    slots: Vec<u128>,
    prog: Vec<Instr>,
    wide: Vec<WideInstr>,
    wbuf: WideBuf,
    /// Sorted by kind: plain, with an enable, with a reset, with both
    /// (`reg_bounds` are where each kind starts), so that each loop of
    /// [`step`](Sim::step) has one body.
    regs: Vec<RegUpd>,
    reg_bounds: [usize; 4],
    reads: Vec<ReadUpd>,
    writes: Vec<WriteUpd>,
    mems: Vec<MemState>,
    /// Next values of the registers, then of the read ports.
    scratch: Vec<u128>,
    dirty: bool,
    cycle: u64,
    ports: Vec<(String, PortId)>,
    port_index: HashMap<String, PortId>,
    signals: HashMap<String, (u32, BitTy)>,
    signal_order: Vec<String>,
    /// Memory name to (word width, limb memories in `mems`).
    mem_index: HashMap<String, (u32, Vec<usize>)>,
    mem_order: Vec<String>,
}

fn sext(x: u128, width: u32) -> i128 {
    let sh = 128 - width;
    ((x << sh) as i128) >> sh
}

impl Sim {
    /// Builds the simulator of `design.top()` with its whole hierarchy.
    ///
    /// Fails with [`SimError::Invalid`] if the design fails the width or
    /// driver checks, with [`SimError::CombLoop`] naming the signals of a
    /// combinational loop (found across instance boundaries, exactly), or with
    /// [`SimError::Structure`] for a malformed hierarchy or a reset that has
    /// the name of a top-level signal.
    pub fn new(design: &Design) -> Result<Sim, SimError> {
        if design.modules.is_empty() {
            return Err(SimError::Structure("the design has no modules".into()));
        }
        let diags: Vec<Diagnostic> = crate::checks::structural(design);
        if !diags.is_empty() {
            return Err(SimError::Invalid(ElabError::from(diags)));
        }
        let mut c = compile::compile(design)?;
        assert!(program::validate(&c.prog, &c.wide, c.slots.len()), "internal: slot index out of range");
        c.prog = program::schedule(std::mem::take(&mut c.prog), &c.wide, c.slots.len());
        let n = c.slots.len();
        let all = |i: u32| i == NONE || (i as usize) < n;
        assert!(c.regs.iter().all(|r| all(r.q) && all(r.next) && all(r.en) && all(r.rst)));
        assert!(c.reads.iter().all(|r| all(r.data) && all(r.en) && all(r.addr)));
        assert!(c.writes.iter().all(|w| all(w.data) && all(w.en) && all(w.addr)));
        let kind = |r: &RegUpd| 2 * usize::from(r.rst != NONE) + usize::from(r.en != NONE);
        c.regs.sort_by_key(|r| (kind(r), r.q));
        let mut reg_bounds = [0; 4];
        for (k, b) in reg_bounds.iter_mut().enumerate() {
            *b = c.regs.iter().take_while(|r| kind(r) < k).count();
        }
        let port_index = c.ports.iter().cloned().collect();
        let mem_order = c.mem_groups.iter().map(|g| g.0.clone()).collect();
        let mem_index = c.mem_groups.into_iter().map(|(n, w, g)| (n, (w, g))).collect();
        Ok(Sim {
            scratch: vec![0; c.regs.len() + c.reads.len()],
            slots: c.slots,
            prog: c.prog,
            wide: c.wide,
            wbuf: WideBuf::default(),
            regs: c.regs,
            reg_bounds,
            reads: c.reads,
            writes: c.writes,
            mems: c.mems,
            dirty: true,
            cycle: 0,
            ports: c.ports,
            port_index,
            signals: c.signals,
            signal_order: c.signal_order,
            mem_index,
            mem_order,
        })
    }

    /// The top-level port `name`: an input, an output or a domain reset.
    pub fn port(&self, name: &str) -> Result<PortId, SimError> {
        self.port_index.get(name).copied().ok_or_else(|| SimError::UnknownPort(name.to_string()))
    }

    /// All top-level ports: the resets first, then the module's ports in
    /// port order.
    pub fn ports(&self) -> &[(String, PortId)] {
        &self.ports
    }

    /// Drives the input port `p` with `value`, masked to the port's width
    /// (pass a negative value as `v as u128`). Takes effect at the next
    /// [`get`](Sim::get), [`peek`](Sim::peek) or [`step`](Sim::step).
    ///
    /// # Panics
    /// If `p` is an output port, or wider than 128 bits (use
    /// [`set_bits`](Sim::set_bits)).
    #[inline]
    pub fn set(&mut self, p: PortId, value: u128) {
        assert!(p.input, "Sim::set: the port is an output");
        assert!(p.width <= 128, "Sim::set: the port is {} bits wide; use set_bits", p.width);
        let v = value & mask(p.width);
        let s = &mut self.slots[p.slot as usize];
        if *s != v {
            *s = v;
            self.dirty = true;
        }
    }

    /// [`set`](Sim::set) by port name ([`SimError::TooWide`] on a port wider
    /// than 128 bits).
    pub fn set_by_name(&mut self, name: &str, value: u128) -> Result<(), SimError> {
        let p = self.port(name)?;
        if !p.input {
            return Err(SimError::NotAnInput(name.to_string()));
        }
        if p.width > 128 {
            return Err(SimError::TooWide { name: name.to_string(), width: p.width });
        }
        self.set(p, value);
        Ok(())
    }

    /// Drives the input port `p`, of any width, with `value` (zero-extended
    /// or truncated to the port's width).
    ///
    /// # Panics
    /// If `p` is an output port.
    pub fn set_bits(&mut self, p: PortId, value: &Bits) {
        assert!(p.input, "Sim::set_bits: the port is an output");
        let v = value.resized(p.width);
        for (k, pair) in v.limbs().chunks(2).enumerate() {
            let x = pair[0] as u128 | (pair.get(1).copied().unwrap_or(0) as u128) << 64;
            let s = &mut self.slots[p.slot as usize + k];
            if *s != x {
                *s = x;
                self.dirty = true;
            }
        }
    }

    /// [`set_bits`](Sim::set_bits) by port name.
    pub fn set_bits_by_name(&mut self, name: &str, value: &Bits) -> Result<(), SimError> {
        let p = self.port(name)?;
        if !p.input {
            return Err(SimError::NotAnInput(name.to_string()));
        }
        self.set_bits(p, value);
        Ok(())
    }

    /// The value of port `p` (raw bits), after settling the combinational
    /// logic if an input or the state changed.
    ///
    /// # Panics
    /// If `p` is wider than 128 bits (use [`get_bits`](Sim::get_bits)).
    #[inline]
    pub fn get(&mut self, p: PortId) -> u128 {
        assert!(p.width <= 128, "Sim::get: the port is {} bits wide; use get_bits", p.width);
        self.settle();
        self.slots[p.slot as usize]
    }

    fn read_bits(&self, slot: u32, width: u32) -> Bits {
        let limbs: Vec<u64> = self.slots[slot as usize..slot as usize + slots_of(width)]
            .iter()
            .flat_map(|&v| [v as u64, (v >> 64) as u64])
            .collect();
        Bits::from_limbs(width, &limbs)
    }

    /// The value of port `p`, of any width, after settling.
    pub fn get_bits(&mut self, p: PortId) -> Bits {
        self.settle();
        self.read_bits(p.slot, p.width)
    }

    /// [`get_bits`](Sim::get_bits) by port name.
    pub fn get_bits_by_name(&mut self, name: &str) -> Result<Bits, SimError> {
        let p = self.port(name)?;
        Ok(self.get_bits(p))
    }

    /// [`peek`](Sim::peek) of a signal of any width.
    pub fn peek_bits(&mut self, hier_name: &str) -> Result<Bits, SimError> {
        let &(slot, ty) = self.signals.get(hier_name).ok_or_else(|| SimError::UnknownSignal(hier_name.to_string()))?;
        self.settle();
        Ok(self.read_bits(slot, ty.width))
    }

    /// The value of port `p` as an integer: sign-extended if the port is
    /// signed, else the raw bits (a 128-bit unsigned value above `i128::MAX`
    /// wraps).
    pub fn get_signed(&mut self, p: PortId) -> i128 {
        let v = self.get(p);
        if p.signed {
            sext(v, p.width)
        } else {
            v as i128
        }
    }

    /// [`get`](Sim::get) by port name ([`SimError::TooWide`] on a port wider
    /// than 128 bits).
    pub fn get_by_name(&mut self, name: &str) -> Result<u128, SimError> {
        let p = self.port(name)?;
        if p.width > 128 {
            return Err(SimError::TooWide { name: name.to_string(), width: p.width });
        }
        Ok(self.get(p))
    }

    /// The value (raw bits) of any signal, by hierarchical name (`sig`,
    /// `inst.sig`, `inst.sub.sig`; resets by their name), after settling
    /// ([`SimError::TooWide`] above 128 bits: use [`peek_bits`](Sim::peek_bits)).
    pub fn peek(&mut self, hier_name: &str) -> Result<u128, SimError> {
        let &(slot, ty) = self.signals.get(hier_name).ok_or_else(|| SimError::UnknownSignal(hier_name.to_string()))?;
        if ty.width > 128 {
            return Err(SimError::TooWide { name: hier_name.to_string(), width: ty.width });
        }
        self.settle();
        Ok(self.slots[slot as usize])
    }

    /// [`peek`](Sim::peek), sign-extended if the signal is signed.
    pub fn peek_signed(&mut self, hier_name: &str) -> Result<i128, SimError> {
        let &(slot, ty) = self.signals.get(hier_name).ok_or_else(|| SimError::UnknownSignal(hier_name.to_string()))?;
        if ty.width > 128 {
            return Err(SimError::TooWide { name: hier_name.to_string(), width: ty.width });
        }
        self.settle();
        let v = self.slots[slot as usize];
        Ok(if ty.signed { sext(v, ty.width) } else { v as i128 })
    }

    /// Hierarchical names of all signals (and resets), in flattening order.
    pub fn signal_names(&self) -> impl Iterator<Item = &str> + '_ {
        self.signal_order.iter().map(String::as_str)
    }

    /// Width and signedness of a signal, by hierarchical name.
    pub fn signal_ty(&self, hier_name: &str) -> Result<BitTy, SimError> {
        self.signals.get(hier_name).map(|s| s.1).ok_or_else(|| SimError::UnknownSignal(hier_name.to_string()))
    }

    /// Runs the combinational program if an input or the state changed since
    /// it last ran. [`get`](Sim::get), [`peek`](Sim::peek) and
    /// [`step`](Sim::step) call it; it is public for timing measurements.
    #[inline]
    pub fn settle(&mut self) {
        if self.dirty {
            program::run(&self.prog, &self.wide, &mut self.slots, &mut self.wbuf);
            self.dirty = false;
        }
    }

    /// One rising edge of every clock (see the module documentation for the
    /// exact order of evaluation and update).
    pub fn step(&mut self) {
        self.settle();
        let s = &mut self.slots;
        let nr = self.regs.len();
        {
            // SAFETY: `new` checked every slot index of `regs` against `slots`.
            let g = |i: u32| unsafe { *s.get_unchecked(i as usize) };
            // all ones when `c` is true (branchless selects: the enables and
            // resets are data)
            let all = |c: bool| 0u128.wrapping_sub(u128::from(c));
            let [_, b1, b2, b3] = self.reg_bounds;
            let (sc, regs) = (&mut self.scratch[..nr], &self.regs[..]);
            for (x, r) in sc[..b1].iter_mut().zip(&regs[..b1]) {
                *x = g(r.next);
            }
            for (x, r) in sc[b1..b2].iter_mut().zip(&regs[b1..b2]) {
                let e = all(g(r.en) != 0);
                *x = (g(r.next) & e) | (g(r.q) & !e);
            }
            for (x, r) in sc[b2..b3].iter_mut().zip(&regs[b2..b3]) {
                let z = all(g(r.rst) == 0);
                *x = (r.rv & z) | (g(r.next) & !z);
            }
            for (x, r) in sc[b3..].iter_mut().zip(&regs[b3..]) {
                let e = all(g(r.en) != 0);
                let z = all(g(r.rst) == 0);
                *x = (r.rv & z) | (((g(r.next) & e) | (g(r.q) & !e)) & !z);
            }
        }
        for (x, r) in self.scratch[nr..].iter_mut().zip(&self.reads) {
            *x = if s[r.en as usize] != 0 {
                let words = &self.mems[r.mem as usize].words;
                let a = s[r.addr as usize];
                if a < words.len() as u128 {
                    words[a as usize]
                } else {
                    0
                }
            } else {
                s[r.data as usize]
            };
        }
        for w in &self.writes {
            if s[w.en as usize] != 0 {
                let words = &mut self.mems[w.mem as usize].words;
                let a = s[w.addr as usize];
                // the bits written: every bit, or the lanes of the strobe
                let m = if w.strobe == NONE {
                    u128::MAX
                } else {
                    let st = s[w.strobe as usize] >> w.lane_lo;
                    (0..w.lanes).filter(|i| (st >> i) & 1 != 0).fold(0u128, |m, i| m | (0xffu128 << (8 * i)))
                };
                let d = s[w.data as usize];
                if a < words.len() as u128 {
                    let x = &mut words[a as usize];
                    *x = (*x & !m) | (d & m);
                }
                if w.fwd != NONE {
                    let x = &mut self.scratch[nr + w.fwd as usize];
                    *x = (*x & !m) | (d & m);
                }
            }
        }
        for (x, r) in self.scratch.iter().zip(&self.regs) {
            // SAFETY: as above.
            unsafe { *s.get_unchecked_mut(r.q as usize) = *x };
        }
        for (x, r) in self.scratch[nr..].iter().zip(&self.reads) {
            s[r.data as usize] = *x;
        }
        self.cycle += 1;
        self.dirty = true;
    }

    /// `n` [`step`](Sim::step)s.
    pub fn step_n(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Number of steps so far.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }

    fn mem(&self, name: &str, addr: u64) -> Result<(u32, &[usize]), SimError> {
        let (w, g) = self.mem_index.get(name).ok_or_else(|| SimError::UnknownMemory(name.to_string()))?;
        let depth = self.mems[g[0]].words.len() as u64;
        if addr >= depth {
            return Err(SimError::AddressOutOfRange { name: name.to_string(), addr, depth });
        }
        Ok((*w, g))
    }

    /// Word `addr` of a memory, by hierarchical name (`mem`, `inst.mem`)
    /// ([`SimError::TooWide`] for words above 128 bits: use
    /// [`mem_read_bits`](Sim::mem_read_bits)).
    pub fn mem_read(&self, hier_name: &str, addr: u64) -> Result<u128, SimError> {
        let (w, g) = self.mem(hier_name, addr)?;
        if w > 128 {
            return Err(SimError::TooWide { name: hier_name.to_string(), width: w });
        }
        Ok(self.mems[g[0]].words[addr as usize])
    }

    /// Word `addr` of a memory of any word width.
    pub fn mem_read_bits(&self, hier_name: &str, addr: u64) -> Result<Bits, SimError> {
        let (w, g) = self.mem(hier_name, addr)?;
        let limbs: Vec<u64> = g
            .iter()
            .flat_map(|&k| {
                let v = self.mems[k].words[addr as usize];
                [v as u64, (v >> 64) as u64]
            })
            .collect();
        Ok(Bits::from_limbs(w, &limbs))
    }

    /// Overwrites word `addr` of a memory (masked to its width), for tests:
    /// a back door, not a port. Read ports see it from the next edge on
    /// ([`SimError::TooWide`] for words above 128 bits).
    pub fn mem_write(&mut self, hier_name: &str, addr: u64, value: u128) -> Result<(), SimError> {
        let (w, g) = self.mem(hier_name, addr)?;
        if w > 128 {
            return Err(SimError::TooWide { name: hier_name.to_string(), width: w });
        }
        let k = g[0];
        self.mems[k].words[addr as usize] = value & mask(w);
        Ok(())
    }

    /// [`mem_write`](Sim::mem_write) of a word of any width.
    pub fn mem_write_bits(&mut self, hier_name: &str, addr: u64, value: &Bits) -> Result<(), SimError> {
        let (w, g) = self.mem(hier_name, addr)?;
        let g = g.to_vec();
        let v = value.resized(w);
        for (k, pair) in g.iter().zip(v.limbs().chunks(2)) {
            self.mems[*k].words[addr as usize] = pair[0] as u128 | (pair.get(1).copied().unwrap_or(0) as u128) << 64;
        }
        Ok(())
    }

    /// Names of all memories, hierarchical.
    pub fn mem_names(&self) -> impl Iterator<Item = &str> + '_ {
        self.mem_order.iter().map(String::as_str)
    }

    /// Number of combinational instructions and of slots of the compiled
    /// program (for reports and performance tests).
    pub fn program_size(&self) -> (usize, usize) {
        (self.prog.len(), self.slots.len())
    }
}
