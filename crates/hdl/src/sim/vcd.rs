//! A VCD waveform of a simulation: every signal of the design (hierarchical
//! names, one scope per instance), sampled once per cycle.
//!
//! ```
//! use slamhdl_hdl::sim::{vcd::Vcd, Sim};
//! use slamhdl_hdl::{ModuleBuilder, Ty, Val};
//! let mut m = ModuleBuilder::new("cnt");
//! let r = m.reg("r", Ty::u(4), Some(0));
//! m.set_next(&r, &(&r.q() + &Val::uint(1, 1)).bits(0, 4));
//! m.output_val("q", &r.q());
//! let mut sim = Sim::new(&m.finish().unwrap()).unwrap();
//! let mut vcd = Vcd::new(&sim, "cnt");
//! for t in 0..3 {
//!     vcd.sample(&mut sim, t);
//!     sim.step();
//! }
//! assert!(vcd.text().contains("$var wire 4 "));
//! ```
//!
//! Time is in cycles (`$timescale 1ns`): sample `t` is the value of every
//! signal during cycle `t`, before its rising edge. Only changes are written.

use std::collections::BTreeMap;
use std::fmt::Write;

use super::{Bits, Sim};

/// A VCD being recorded.
pub struct Vcd {
    /// (hierarchical name, width, identifier) per signal.
    signals: Vec<(String, u32, String)>,
    last: Vec<Option<Bits>>,
    text: String,
}

/// The VCD identifier of signal `i`: printable ASCII `!`..`~`, base 94.
fn ident(mut i: usize) -> String {
    let mut s = String::new();
    loop {
        s.push((b'!' + (i % 94) as u8) as char);
        i /= 94;
        if i == 0 {
            return s;
        }
        i -= 1;
    }
}

#[derive(Default)]
struct Scope {
    vars: Vec<(String, u32, String)>,
    children: BTreeMap<String, Scope>,
}

fn write_scope(out: &mut String, name: &str, s: &Scope) {
    let _ = writeln!(out, "$scope module {name} $end");
    for (n, w, id) in &s.vars {
        let _ = writeln!(out, "$var wire {w} {id} {n} $end");
    }
    for (n, c) in &s.children {
        write_scope(out, n, c);
    }
    let _ = writeln!(out, "$upscope $end");
}

impl Vcd {
    /// Declares every signal of `sim`'s design under the top scope `top`.
    pub fn new(sim: &Sim, top: &str) -> Vcd {
        let mut signals = Vec::new();
        let mut root = Scope::default();
        for (i, name) in sim.signal_names().enumerate() {
            let width = sim.signal_ty(name).map(|t| t.width).unwrap_or(1);
            let id = ident(i);
            let mut parts: Vec<&str> = name.split('.').collect();
            let leaf = parts.pop().unwrap_or(name).to_string();
            let mut scope = &mut root;
            for p in parts {
                scope = scope.children.entry(p.to_string()).or_default();
            }
            scope.vars.push((leaf, width, id.clone()));
            signals.push((name.to_string(), width, id));
        }
        let mut text = String::from("$comment slamhdl DSL simulator $end\n$timescale 1ns $end\n");
        write_scope(&mut text, top, &root);
        text.push_str("$enddefinitions $end\n");
        let n = signals.len();
        Vcd { signals, last: vec![None; n], text }
    }

    /// Records the values of cycle `t` (only the signals that changed).
    pub fn sample(&mut self, sim: &mut Sim, t: u64) {
        let _ = writeln!(self.text, "#{t}");
        for (k, (name, width, id)) in self.signals.iter().enumerate() {
            let Ok(v) = sim.peek_bits(name) else { continue };
            if self.last[k].as_ref() == Some(&v) {
                continue;
            }
            if *width == 1 {
                let _ = writeln!(self.text, "{}{id}", u8::from(v.bit(0)));
            } else {
                let _ = writeln!(self.text, "b{} {id}", v.to_bin());
            }
            self.last[k] = Some(v);
        }
    }

    /// The file's text so far.
    pub fn text(&self) -> &str {
        &self.text
    }
}
