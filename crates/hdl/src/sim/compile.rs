//! Flattening the hierarchy into one dependency graph and scheduling it into a
//! [`program`](super::program).
//!
//! Every expression and every signal of every module instance becomes a node.
//! A node is a constant, an external input (top-level input or reset), a state
//! element (register output or memory read data), an alias of another node
//! (`Sig`, a wire and its assignment, a child input and the parent expression
//! driving it, a parent's instance-output signal and the child's output), or
//! an operation. The strongly connected components of the graph give both the
//! combinational loops (reported by name) and, without loops, the evaluation
//! order. Slots are then handed out in that order: an alias takes the slot of
//! the node it aliases, an operation gets a fresh slot and an instruction
//! (unless it keeps the bits, see [`program`](super::program)).

use super::program::{Instr, MemState, ReadUpd, RegUpd, WriteUpd, NONE};
use super::wide::{slots_of, WOp, WideInstr};
use super::{PortId, SimError};
use crate::checks::graph::{cycle_in, is_loop, sccs};
use crate::ir::{BitTy, CmpOp, Design, Module, Op, ReadMode, ReduceOp, SignalKind};
use std::collections::HashMap;

/// Mask of the low `w` bits (`1 <= w <= 128`).
pub(crate) fn mask(w: u32) -> u128 {
    if w >= 128 {
        u128::MAX
    } else {
        (1u128 << w) - 1
    }
}

#[derive(Clone, Copy, Debug)]
enum Node {
    /// Not filled in yet (never survives construction).
    Pending,
    Const(u128),
    External,
    State,
    Alias(u32),
    /// Expression `e` of module `m`, whose expression nodes start at `base`.
    Expr {
        m: u32,
        e: u32,
        base: u32,
    },
}

struct FlatMem {
    name: String,
    width: u32,
    depth: u32,
    init: Vec<u128>,
    /// (data, enable, address) nodes.
    reads: Vec<(u32, u32, u32)>,
    /// (enable, address, data, strobe | NONE) nodes, and the index in
    /// `reads` of the read of a write-first port (its read data takes the
    /// written lanes) or NONE.
    writes: Vec<(u32, u32, u32, u32, u32)>,
}

struct Builder<'d> {
    d: &'d Design,
    nodes: Vec<Node>,
    ty: Vec<BitTy>,
    /// Hierarchical names of signal nodes.
    names: HashMap<u32, String>,
    /// Signals in declaration order (for `peek`): name, node, type.
    signals: Vec<(String, u32, BitTy)>,
    /// (q, next, enable | NONE, reset_n | NONE, reset value).
    regs: Vec<(u32, u32, u32, u32, u128)>,
    mems: Vec<FlatMem>,
}

/// The output of compilation.
pub(crate) struct Compiled {
    pub slots: Vec<u128>,
    pub prog: Vec<Instr>,
    pub wide: Vec<WideInstr>,
    /// Per memory of the design (hierarchical name, word width): its limb
    /// memories in `mems`, least significant first.
    pub mem_groups: Vec<(String, u32, Vec<usize>)>,
    pub regs: Vec<RegUpd>,
    pub reads: Vec<ReadUpd>,
    pub writes: Vec<WriteUpd>,
    pub mems: Vec<MemState>,
    pub ports: Vec<(String, PortId)>,
    pub signals: HashMap<String, (u32, BitTy)>,
    pub signal_order: Vec<String>,
}

fn structure(msg: String) -> SimError {
    SimError::Structure(msg)
}

impl<'d> Builder<'d> {
    fn push(&mut self, n: Node, t: BitTy) -> u32 {
        self.nodes.push(n);
        self.ty.push(t);
        (self.nodes.len() - 1) as u32
    }

    /// Flattens module `mi` under `prefix`; `inputs` maps input port names to
    /// the parent's nodes (`None` for the top); `resets[k]` is the reset_n node
    /// of the module's domain `k`. Returns the node of the module's first
    /// signal.
    fn instantiate(
        &mut self,
        mi: usize,
        prefix: &str,
        inputs: Option<&HashMap<&str, u32>>,
        resets: &[u32],
    ) -> Result<u32, SimError> {
        let d = self.d;
        let m: &Module = &d.modules[mi];
        let ebase = self.nodes.len() as u32;
        for e in &m.exprs {
            self.push(Node::Pending, e.ty);
        }
        let sbase = self.nodes.len() as u32;
        for s in &m.signals {
            self.push(Node::Pending, s.ty);
        }
        for (i, e) in m.exprs.iter().enumerate() {
            self.nodes[ebase as usize + i] = match e.op {
                Op::Const(v) => Node::Const(v & mask(e.ty.width)),
                Op::Param(p) => Node::Const(
                    m.params.get(p.0 as usize).map_or(0, |p| p.value) & mask(e.ty.width),
                ),
                Op::Sig(s) => Node::Alias(sbase + s.0),
                _ => Node::Expr { m: mi as u32, e: i as u32, base: ebase },
            };
        }

        // Instances first, so that their outputs exist.
        for inst in &m.instances {
            let child_inputs: HashMap<&str, u32> = inst.inputs.iter().map(|(n, e)| (n.as_str(), ebase + e.0)).collect();
            let child = &d.modules[inst.module];
            let mut child_resets = Vec::with_capacity(child.domains.len());
            for k in 0..child.domains.len() {
                let pd = inst.domains.get(k).ok_or_else(|| {
                    structure(format!("instance `{prefix}{}` does not map domain {k} of `{}`", inst.name, child.name))
                })?;
                child_resets.push(*resets.get(pd.0 as usize).ok_or_else(|| {
                    structure(format!(
                        "instance `{prefix}{}` maps to domain #{}, which does not exist",
                        inst.name, pd.0
                    ))
                })?);
            }
            let cbase =
                self.instantiate(inst.module, &format!("{prefix}{}.", inst.name), Some(&child_inputs), &child_resets)?;
            for (port, sig) in &inst.outputs {
                let cs = child.find(port).filter(|&c| child.signal(c).output).ok_or_else(|| {
                    structure(format!("instance `{prefix}{}`: `{}` has no output `{port}`", inst.name, child.name))
                })?;
                self.nodes[(sbase + sig.0) as usize] = Node::Alias(cbase + cs.0);
            }
        }

        let mut driver = vec![NONE; m.signals.len()];
        for a in &m.assigns {
            driver[a.target.0 as usize] = ebase + a.value.0;
        }
        for (i, s) in m.signals.iter().enumerate() {
            let v = sbase as usize + i;
            let name = format!("{prefix}{}", s.name);
            self.nodes[v] = match s.kind {
                SignalKind::Input => match inputs {
                    None => Node::External,
                    Some(map) => Node::Alias(
                        *map.get(s.name.as_str())
                            .ok_or_else(|| structure(format!("input `{name}` is not connected")))?,
                    ),
                },
                SignalKind::Wire => {
                    if driver[i] == NONE {
                        return Err(structure(format!("wire `{name}` is undriven")));
                    }
                    Node::Alias(driver[i])
                }
                SignalKind::Reg | SignalKind::MemRead => Node::State,
                SignalKind::InstanceOutput => match self.nodes[v] {
                    Node::Pending => return Err(structure(format!("instance output `{name}` is not connected"))),
                    n => n,
                },
            };
            self.names.insert(v as u32, name.clone());
            self.signals.push((name, v as u32, s.ty));
        }

        for r in &m.regs {
            let rst = match r.reset {
                Some(_) => *resets
                    .get(r.domain.0 as usize)
                    .ok_or_else(|| structure(format!("register `{prefix}{}` has no domain", m.signal(r.q).name)))?,
                None => NONE,
            };
            self.regs.push((
                sbase + r.q.0,
                ebase + r.next.0,
                r.enable.map_or(NONE, |e| ebase + e.0),
                rst,
                r.reset.unwrap_or(0) & mask(m.signal(r.q).ty.width),
            ));
        }
        for mem in &m.mems {
            // The array has 2^addr_width words, as the emitted Verilog does:
            // every address names a real word (see the module doc).
            let words = 1usize << mem.addr_width;
            let mut init = vec![0u128; words];
            if let Some(words) = &mem.init {
                for (w, v) in init.iter_mut().zip(words) {
                    *w = v & mask(mem.width);
                }
            }
            self.mems.push(FlatMem {
                name: format!("{prefix}{}", mem.name),
                width: mem.width,
                depth: words as u32,
                init,
                reads: mem.reads.iter().map(|r| (sbase + r.data.0, ebase + r.enable.0, ebase + r.addr.0)).collect(),
                writes: mem
                    .writes
                    .iter()
                    .map(|w| {
                        let wf = mem.ports.get(w.port as usize).is_some_and(|p| p.mode == ReadMode::WriteFirst);
                        let fwd = match mem.reads.iter().position(|r| r.port == w.port) {
                            Some(i) if wf => i as u32,
                            _ => NONE,
                        };
                        let strobe = w.strobe.map_or(NONE, |st| ebase + st.0);
                        (ebase + w.enable.0, ebase + w.addr.0, ebase + w.data.0, strobe, fwd)
                    })
                    .collect(),
            });
        }
        Ok(sbase)
    }

    fn succ(&self) -> Vec<Vec<u32>> {
        let d = self.d;
        self.nodes
            .iter()
            .map(|n| match *n {
                Node::Alias(t) => vec![t],
                Node::Expr { m, e, base } => Module::operands(&d.modules[m as usize].exprs[e as usize].op)
                    .into_iter()
                    .map(|o| base + o.0)
                    .collect(),
                _ => vec![],
            })
            .collect()
    }
}

/// Flattens and schedules `d` (which passed the structural checks).
pub(crate) fn compile(d: &Design) -> Result<Compiled, SimError> {
    let top = d.top();
    let mut b = Builder {
        d,
        nodes: Vec::new(),
        ty: Vec::new(),
        names: HashMap::new(),
        signals: Vec::new(),
        regs: Vec::new(),
        mems: Vec::new(),
    };

    // Reset inputs of the top-level domains (shared by name).
    let mut reset_ports: Vec<(String, u32)> = Vec::new();
    let mut resets = Vec::new();
    for dom in &top.domains {
        if top.find(&dom.reset_n).is_some() {
            return Err(structure(format!(
                "the reset `{}` of a clock domain has the same name as a signal of `{}`",
                dom.reset_n, top.name
            )));
        }
        let node = match reset_ports.iter().find(|(n, _)| *n == dom.reset_n) {
            Some(&(_, node)) => node,
            None => {
                let node = b.push(Node::External, BitTy::u(1));
                b.names.insert(node, dom.reset_n.clone());
                b.signals.push((dom.reset_n.clone(), node, BitTy::u(1)));
                reset_ports.push((dom.reset_n.clone(), node));
                node
            }
        };
        resets.push(node);
    }
    let top_base = b.instantiate(d.modules.len() - 1, "", None, &resets)?;

    // Loops and order.
    let succ = b.succ();
    let comps = sccs(&succ);
    if let Some(comp) = comps.iter().find(|c| is_loop(c, &succ)) {
        let cycle = cycle_in(comp, &succ);
        let mut names: Vec<String> = cycle.iter().filter_map(|v| b.names.get(v).cloned()).collect();
        if names.is_empty() {
            names = cycle.iter().map(|v| format!("<expression node {v}>")).collect();
        }
        return Err(SimError::CombLoop(names));
    }

    // Slots.
    let n = b.nodes.len();
    let mut slot_of = vec![NONE; n];
    let mut slots: Vec<u128> = Vec::new();
    let mut consts: HashMap<(u128, usize), u32> = HashMap::new();
    let mut prog: Vec<Instr> = Vec::new();
    let mut wide: Vec<WideInstr> = Vec::new();
    // `n` fresh slots (a value of `ceil(w / 128)` slots), the first `v`.
    let fresh = |slots: &mut Vec<u128>, v: u128, n: usize| {
        slots.push(v);
        slots.extend(std::iter::repeat_n(0, n - 1));
        (slots.len() - n) as u32
    };
    for comp in &comps {
        let v = comp[0] as usize;
        let nv = slots_of(b.ty[v].width);
        let s = match b.nodes[v] {
            Node::Pending => return Err(structure(format!("internal: node {v} left unfilled"))),
            Node::Const(c) => *consts.entry((c, nv)).or_insert_with(|| fresh(&mut slots, c, nv)),
            Node::External | Node::State => fresh(&mut slots, 0, nv),
            Node::Alias(t) => slot_of[t as usize],
            Node::Expr { m, e, base } => {
                let ex = &d.modules[m as usize].exprs[e as usize];
                let at = |x: crate::ir::ExprId| slot_of[(base + x.0) as usize];
                let ty_of = |x: crate::ir::ExprId| b.ty[(base + x.0) as usize];
                let w = ex.ty.width;
                let mk = mask(w);
                let same_slots = |x: crate::ir::ExprId| slots_of(ty_of(x).width) == nv;
                // Instructions that keep the operand's bits reuse its slot.
                let alias = match &ex.op {
                    Op::Cast(a) => Some(at(*a)),
                    Op::Ext(a) if (!ty_of(*a).signed && same_slots(*a)) || ty_of(*a).width == w => Some(at(*a)),
                    Op::Slice(a, 0) if ty_of(*a).width == w => Some(at(*a)),
                    Op::Concat(parts) if parts.len() == 1 => Some(at(parts[0])),
                    _ => None,
                };
                let operands = Module::operands(&ex.op);
                let is_wide = w > 128 || operands.iter().any(|&o| ty_of(o).width > 128);
                if let Some(s) = alias {
                    s
                } else if is_wide {
                    let dst = fresh(&mut slots, 0, nv);
                    let arg = |x: &crate::ir::ExprId| (at(*x), ty_of(*x).width);
                    let (op, args) = match &ex.op {
                        Op::Not(a) => (WOp::Not, vec![arg(a)]),
                        Op::Neg(a) => (WOp::Neg, vec![arg(a)]),
                        Op::Ext(a) => (WOp::Ext, vec![arg(a)]),
                        Op::Add(a, c) => (WOp::Add, vec![arg(a), arg(c)]),
                        Op::Sub(a, c) => (WOp::Sub, vec![arg(a), arg(c)]),
                        Op::Mul(a, c) => (WOp::Mul, vec![arg(a), arg(c)]),
                        Op::And(a, c) => (WOp::And, vec![arg(a), arg(c)]),
                        Op::Or(a, c) => (WOp::Or, vec![arg(a), arg(c)]),
                        Op::Xor(a, c) => (WOp::Xor, vec![arg(a), arg(c)]),
                        Op::Cmp(op, a, c) => match op {
                            CmpOp::Eq => (WOp::Eq, vec![arg(a), arg(c)]),
                            CmpOp::Ne => (WOp::Ne, vec![arg(a), arg(c)]),
                            CmpOp::Lt => (WOp::Lt, vec![arg(a), arg(c)]),
                            CmpOp::Le => (WOp::Le, vec![arg(a), arg(c)]),
                            CmpOp::Gt => (WOp::Lt, vec![arg(c), arg(a)]),
                            CmpOp::Ge => (WOp::Le, vec![arg(c), arg(a)]),
                        },
                        Op::Reduce(op, a) => (
                            match op {
                                ReduceOp::And => WOp::RedAnd,
                                ReduceOp::Or => WOp::RedOr,
                                ReduceOp::Xor => WOp::RedXor,
                            },
                            vec![arg(a)],
                        ),
                        Op::Slice(a, lo) => (WOp::Slice(*lo), vec![arg(a)]),
                        Op::Concat(parts) => (WOp::Concat, parts.iter().map(arg).collect()),
                        Op::Mux(s, a, c) => (WOp::Mux, vec![arg(s), arg(a), arg(c)]),
                        Op::Const(_) | Op::Param(_) | Op::Sig(_) | Op::Cast(_) => unreachable!("handled above"),
                    };
                    let signed = match &ex.op {
                        Op::Mux(..) | Op::Concat(_) | Op::Slice(..) | Op::Reduce(..) => false,
                        _ => operands.first().is_some_and(|&o| ty_of(o).signed),
                    };
                    prog.push(Instr::Wide { i: wide.len() as u32 });
                    wide.push(WideInstr { op, d: dst, dw: w, signed, args });
                    dst
                } else {
                    let dst = fresh(&mut slots, 0, 1);
                    let sh = |x: crate::ir::ExprId| 128 - ty_of(x).width;
                    match &ex.op {
                        Op::Not(a) => prog.push(Instr::Not { d: dst, a: at(*a), m: mk }),
                        Op::Neg(a) => prog.push(Instr::Neg { d: dst, a: at(*a), m: mk }),
                        Op::Add(a, c) => prog.push(Instr::Add { d: dst, a: at(*a), b: at(*c), m: mk }),
                        Op::Sub(a, c) => prog.push(Instr::Sub { d: dst, a: at(*a), b: at(*c), m: mk }),
                        Op::Mul(a, c) => {
                            if ty_of(*a).signed {
                                prog.push(Instr::MulS {
                                    d: dst,
                                    a: at(*a),
                                    b: at(*c),
                                    sa: sh(*a) as u8,
                                    sb: sh(*c) as u8,
                                    m: mk,
                                })
                            } else {
                                prog.push(Instr::MulU { d: dst, a: at(*a), b: at(*c), m: mk })
                            }
                        }
                        Op::And(a, c) => prog.push(Instr::And { d: dst, a: at(*a), b: at(*c) }),
                        Op::Or(a, c) => prog.push(Instr::Or { d: dst, a: at(*a), b: at(*c) }),
                        Op::Xor(a, c) => prog.push(Instr::Xor { d: dst, a: at(*a), b: at(*c) }),
                        Op::Cmp(op, a, c) => {
                            let (x, y) = (at(*a), at(*c));
                            let signed = ty_of(*a).signed;
                            let s = sh(*a);
                            prog.push(match (op, signed) {
                                (CmpOp::Eq, _) => Instr::Eq { d: dst, a: x, b: y },
                                (CmpOp::Ne, _) => Instr::Ne { d: dst, a: x, b: y },
                                (CmpOp::Lt, false) => Instr::LtU { d: dst, a: x, b: y },
                                (CmpOp::Le, false) => Instr::LeU { d: dst, a: x, b: y },
                                (CmpOp::Gt, false) => Instr::LtU { d: dst, a: y, b: x },
                                (CmpOp::Ge, false) => Instr::LeU { d: dst, a: y, b: x },
                                (CmpOp::Lt, true) => Instr::LtS { d: dst, a: x, b: y, sh: s },
                                (CmpOp::Le, true) => Instr::LeS { d: dst, a: x, b: y, sh: s },
                                (CmpOp::Gt, true) => Instr::LtS { d: dst, a: y, b: x, sh: s },
                                (CmpOp::Ge, true) => Instr::LeS { d: dst, a: y, b: x, sh: s },
                            });
                        }
                        Op::Reduce(op, a) => prog.push(match op {
                            ReduceOp::And => Instr::RedAnd { d: dst, a: at(*a), m: mask(ty_of(*a).width) },
                            ReduceOp::Or => Instr::RedOr { d: dst, a: at(*a) },
                            ReduceOp::Xor => Instr::RedXor { d: dst, a: at(*a) },
                        }),
                        Op::Slice(a, lo) => prog.push(Instr::Slice { d: dst, a: at(*a), lo: *lo, m: mk }),
                        Op::Concat(parts) => {
                            prog.push(Instr::Copy { d: dst, a: at(parts[0]) });
                            for p in &parts[1..] {
                                prog.push(Instr::Push { d: dst, a: at(*p), sh: ty_of(*p).width });
                            }
                        }
                        Op::Ext(a) => prog.push(Instr::SExt { d: dst, a: at(*a), sh: sh(*a), m: mk }),
                        Op::Mux(s, a, c) => prog.push(Instr::Mux { d: dst, s: at(*s), a: at(*a), b: at(*c) }),
                        Op::Const(_) | Op::Param(_) | Op::Sig(_) | Op::Cast(_) => unreachable!("handled above"),
                    }
                    dst
                }
            }
        };
        slot_of[v] = s;
    }
    debug_assert!(slot_of.iter().all(|&s| s != NONE));

    // Sequential updates.
    // A register wider than 128 bits is one update per slot (its reset
    // value is zero-extended: see `Register::reset`).
    let regs = b
        .regs
        .iter()
        .flat_map(|&(q, next, en, rst, rv)| {
            let n = slots_of(b.ty[q as usize].width) as u32;
            let (q, next) = (slot_of[q as usize], slot_of[next as usize]);
            let en = if en == NONE { NONE } else { slot_of[en as usize] };
            let rst = if rst == NONE { NONE } else { slot_of[rst as usize] };
            (0..n).map(move |k| RegUpd { q: q + k, next: next + k, en, rst, rv: if k == 0 { rv } else { 0 } })
        })
        .collect();
    // A memory wider than 128 bits is one limb memory per slot of its word,
    // each with a copy of every port (the byte lanes of limb `k` are strobe
    // bits `16 k ..`).
    let mut reads = Vec::new();
    let mut writes = Vec::new();
    let mut mems = Vec::new();
    let mut mem_groups = Vec::new();
    for fm in b.mems.into_iter() {
        debug_assert_eq!(fm.init.len(), fm.depth as usize);
        let nl = slots_of(fm.width);
        let nr = fm.reads.len() as u32;
        let rbase = reads.len() as u32;
        let mut group = Vec::new();
        for k in 0..nl {
            let idx = mems.len() as u32;
            let lw = (fm.width - 128 * k as u32).min(128);
            for &(data, en, addr) in &fm.reads {
                reads.push(ReadUpd {
                    mem: idx,
                    data: slot_of[data as usize] + k as u32,
                    en: slot_of[en as usize],
                    addr: slot_of[addr as usize],
                });
            }
            for &(en, addr, data, strobe, fwd) in &fm.writes {
                let lane0 = 16 * k as u32;
                writes.push(WriteUpd {
                    mem: idx,
                    en: slot_of[en as usize],
                    addr: slot_of[addr as usize],
                    data: slot_of[data as usize] + k as u32,
                    strobe: if strobe == NONE { NONE } else { slot_of[strobe as usize] + lane0 / 128 },
                    lane_lo: lane0 % 128,
                    lanes: if strobe == NONE { 0 } else { lw / 8 },
                    fwd: if fwd == NONE { NONE } else { rbase + k as u32 * nr + fwd },
                });
            }
            // ROM contents are zero-extended words (see `Memory::init`).
            let words = if k == 0 { fm.init.clone() } else { vec![0; fm.init.len()] };
            group.push(mems.len());
            mems.push(MemState { words });
        }
        mem_groups.push((fm.name, fm.width, group));
    }

    // Ports: clocks are not ports (a step ticks every clock); resets are.
    let mut ports = Vec::new();
    for (name, node) in &reset_ports {
        ports.push((name.clone(), PortId { slot: slot_of[*node as usize], width: 1, signed: false, input: true }));
    }
    for p in &top.ports {
        let s = top.signal(*p);
        let node = (top_base + p.0) as usize;
        ports.push((
            s.name.clone(),
            PortId { slot: slot_of[node], width: s.ty.width, signed: s.ty.signed, input: s.kind == SignalKind::Input },
        ));
    }
    let mut signals = HashMap::new();
    let mut signal_order = Vec::new();
    for (name, node, ty) in b.signals {
        signals.insert(name.clone(), (slot_of[node as usize], ty));
        signal_order.push(name);
    }
    Ok(Compiled { slots, prog, wide, mem_groups, regs, reads, writes, mems, ports, signals, signal_order })
}
