//! The Verilog-2005 emitter: one module per file, deterministic text.
//!
//! Every IR operator node becomes one `wire` named `tmp_<n>` of exactly its
//! width and signedness, whose right-hand side has operands of that same width
//! (or, for comparisons, of equal widths), so Verilog's context-determined
//! widths and its signed/unsigned mixing never change a result. Constants are
//! sized literals (`8'h05`, `10'sh3f6`). Signals keep their DSL names, and
//! named constants ([`crate::ir::Op::Param`], e.g. the states of a
//! [`crate::blocks::fsm::Fsm`]) become sized `localparam`s (`localparam [1:0]
//! CTRL_IDLE = 2'd0;`), declared only when something reads them.
//!
//! Bits that nothing reads (for instance the carry of a sum of which only the
//! low bits are used, or an input a block ignores) are collected into one wire
//! named `unused_bits`, so `verilator -Wall` has nothing to report without any
//! waiver (Verilator ignores signals matching `*unused*`).
//!
//! Registers: `always @(posedge clk)` with a synchronous active-low reset when
//! they have a reset value. Memories follow UG901's block RAM templates:
//! simple dual port (write port and registered read port in separate
//! processes), byte-write enables (one `if` per 8-bit lane, the template's
//! loop unrolled), true dual port (one process per read-write port, in
//! read-first or write-first form), and the output register of a latency-2
//! read (a plain register after the read register, no reset, no enable, so
//! that it packs into the block RAM's DOB register); the array has `2^addr_width` words, as in the simulator, so every address is a
//! real word and no guard logic sits in front of the block RAM.

use crate::ir::{CmpOp, Design, Expr, ExprId, MemStyle, Module, Op, PortKind, ReadMode, ReduceOp, SignalKind};
use std::fmt::Write;

/// What the emitter writes in each file's header.
#[derive(Clone, Debug, Default)]
pub struct EmitOptions {
    /// Generator name and version, e.g. `slamhdl 0.1.0`.
    pub generator: String,
    /// The configuration's name.
    pub config_name: String,
    /// A hash of the configuration file.
    pub config_hash: String,
}

/// One emitted file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VerilogFile {
    /// File name (`<module>.v`).
    pub name: String,
    /// Its text.
    pub text: String,
}

/// Emit every module of the design, in order (submodules first).
pub fn emit_design(design: &Design, opts: &EmitOptions) -> Vec<VerilogFile> {
    design
        .modules
        .iter()
        .map(|m| VerilogFile { name: format!("{}.v", m.name), text: emit_module(m, design, opts) })
        .collect()
}

fn range(width: u32) -> String {
    if width == 1 {
        String::new()
    } else {
        format!("[{}:0] ", width - 1)
    }
}

fn decl_ty(width: u32, signed: bool) -> String {
    format!("{}{}", if signed { "signed " } else { "" }, range(width))
}

/// A sized literal, in hexadecimal (`N'h...`, `N'sh...`) at any width `N`;
/// `value`'s bits above 128 are zero (see [`crate::ir::Op::Const`]).
pub fn literal(width: u32, signed: bool, value: u128) -> String {
    let v = value & crate::value::mask(width);
    format!("{width}'{}h{v:x}", if signed { "s" } else { "" })
}

struct Emitter<'a> {
    m: &'a Module,
    /// Names of expression nodes (signals, tmp wires) or inline literals.
    names: Vec<String>,
}

impl<'a> Emitter<'a> {
    fn operand(&self, id: ExprId) -> &str {
        &self.names[id.0 as usize]
    }

    /// A reference to bit `i` of a named node of `width` bits.
    fn bit(&self, id: ExprId, i: u32) -> String {
        let e = self.m.expr(id);
        if let Op::Const(c) = e.op {
            return format!("1'b{}", c.checked_shr(i).unwrap_or(0) & 1);
        }
        let n = self.operand(id);
        if e.ty.width == 1 {
            n.to_string()
        } else {
            format!("{n}[{i}]")
        }
    }

    fn part(&self, id: ExprId, lo: u32, width: u32) -> String {
        let e = self.m.expr(id);
        if let Op::Const(c) = e.op {
            return literal(width, false, c.checked_shr(lo).unwrap_or(0));
        }
        if width == 1 {
            return self.bit(id, lo);
        }
        if lo == 0 && width == e.ty.width {
            return self.operand(id).to_string();
        }
        format!("{}[{}:{}]", self.operand(id), lo + width - 1, lo)
    }

    fn rhs(&self, i: usize, e: &Expr) -> String {
        let w = e.ty.width;
        let o = |id: &ExprId| self.operand(*id).to_string();
        match &e.op {
            Op::Const(c) => literal(w, e.ty.signed, *c),
            Op::Sig(s) => self.m.signal(*s).name.clone(),
            Op::Param(p) => self.m.params[p.0 as usize].name.clone(),
            Op::Not(a) => format!("~{}", o(a)),
            Op::Neg(a) => format!("-{}", o(a)),
            Op::Add(a, b) => format!("{} + {}", o(a), o(b)),
            Op::Sub(a, b) => format!("{} - {}", o(a), o(b)),
            Op::Mul(..) => {
                // both operands extended to the product's width (see emit_module)
                format!("{0}_a * {0}_b", self.names[i])
            }
            Op::And(a, b) => format!("{} & {}", o(a), o(b)),
            Op::Or(a, b) => format!("{} | {}", o(a), o(b)),
            Op::Xor(a, b) => format!("{} ^ {}", o(a), o(b)),
            Op::Cmp(c, a, b) => {
                let op = match c {
                    CmpOp::Eq => "==",
                    CmpOp::Ne => "!=",
                    CmpOp::Lt => "<",
                    CmpOp::Le => "<=",
                    CmpOp::Gt => ">",
                    CmpOp::Ge => ">=",
                };
                format!("{} {op} {}", o(a), o(b))
            }
            Op::Reduce(r, a) => {
                let op = match r {
                    ReduceOp::And => "&",
                    ReduceOp::Or => "|",
                    ReduceOp::Xor => "^",
                };
                format!("{op}{}", o(a))
            }
            Op::Slice(a, lo) => self.part(*a, *lo, w),
            Op::Concat(parts) => {
                let p: Vec<String> = parts
                    .iter()
                    .map(|p| {
                        let pe = self.m.expr(*p);
                        match pe.op {
                            Op::Const(c) => literal(pe.ty.width, false, c),
                            _ => o(p),
                        }
                    })
                    .collect();
                format!("{{{}}}", p.join(", "))
            }
            Op::Ext(a) => self.extend(*a, w),
            Op::Cast(a) => o(a),
            Op::Mux(s, a, b) => format!("{} ? {} : {}", o(s), o(a), o(b)),
        }
    }

    fn extend(&self, a: ExprId, w: u32) -> String {
        let ae = self.m.expr(a);
        let k = w - ae.ty.width;
        if k == 0 {
            return self.operand(a).to_string();
        }
        // (a negative constant extended above 128 bits takes the general form)
        if let (Op::Const(c), true) = (&ae.op, w <= 128) {
            let c = *c;
            let v = if ae.ty.signed && (c >> (ae.ty.width - 1)) & 1 == 1 { c | !crate::value::mask(ae.ty.width) } else { c };
            return literal(w, false, v);
        }
        let fill = if ae.ty.signed { self.bit(a, ae.ty.width - 1) } else { "1'b0".to_string() };
        if k == 1 {
            format!("{{{fill}, {}}}", self.operand(a))
        } else {
            format!("{{{{{k}{{{fill}}}}}, {}}}", self.operand(a))
        }
    }
}

/// Which bits of every expression node and every signal are read.
fn usage(m: &Module) -> (Vec<Vec<bool>>, Vec<Vec<bool>>) {
    let mut eu: Vec<Vec<bool>> = m.exprs.iter().map(|e| vec![false; e.ty.width as usize]).collect();
    let mut su: Vec<Vec<bool>> = m.signals.iter().map(|s| vec![s.output; s.ty.width as usize]).collect();
    let mut roots: Vec<ExprId> = vec![];
    roots.extend(m.assigns.iter().map(|a| a.value));
    for r in &m.regs {
        roots.push(r.next);
        roots.extend(r.enable);
    }
    for mem in &m.mems {
        for w in &mem.writes {
            roots.extend([w.enable, w.addr, w.data]);
            roots.extend(w.strobe);
        }
        for r in &mem.reads {
            roots.extend([r.enable, r.addr]);
        }
    }
    for i in &m.instances {
        roots.extend(i.inputs.iter().map(|(_, e)| *e));
    }
    for r in roots {
        eu[r.0 as usize].iter_mut().for_each(|b| *b = true);
    }
    // operands have smaller indices: one backward pass propagates usage
    for i in (0..m.exprs.len()).rev() {
        let used_any = eu[i].iter().any(|&b| b);
        if !used_any {
            continue;
        }
        let e = &m.exprs[i];
        match &e.op {
            Op::Slice(a, lo) => {
                for b in 0..e.ty.width {
                    if eu[i][b as usize] {
                        eu[a.0 as usize][(lo + b) as usize] = true;
                    }
                }
            }
            Op::Sig(s) => {
                for b in 0..e.ty.width as usize {
                    if eu[i][b] {
                        su[s.0 as usize][b] = true;
                    }
                }
            }
            op => {
                for a in Module::operands(op) {
                    eu[a.0 as usize].iter_mut().for_each(|b| *b = true);
                }
            }
        }
    }
    (eu, su)
}

/// Emit one module of `design` (which holds the modules it instantiates).
pub fn emit_module(m: &Module, design: &Design, opts: &EmitOptions) -> String {
    let mut out = String::new();
    let (eu, su) = usage(m);

    // ---- names
    let mut names = vec![String::new(); m.exprs.len()];
    for (i, e) in m.exprs.iter().enumerate() {
        names[i] = match &e.op {
            Op::Sig(s) => m.signal(*s).name.clone(),
            Op::Param(p) => m.params[p.0 as usize].name.clone(),
            Op::Const(c) => literal(e.ty.width, e.ty.signed, *c),
            _ => format!("tmp_{i}"),
        };
    }
    let em = Emitter { m, names };

    // ---- header
    let _ = writeln!(out, "// Generated by {}. Do not edit: edit the configuration and regenerate.", opts.generator);
    let _ = writeln!(out, "// Configuration: {} (sha256 {})", opts.config_name, opts.config_hash);
    let _ = writeln!(out, "// Module: {}", m.name);
    if !m.doc.is_empty() {
        for line in m.doc.lines() {
            let _ = writeln!(out, "// {line}");
        }
    }
    if let Some(l) = m.latency {
        let _ = writeln!(out, "// Latency: {l} cycles");
    }
    let _ = writeln!(out, "`default_nettype none");
    let _ = writeln!(out);

    // ---- ports
    let mut port_lines: Vec<String> = vec![];
    let attrs = |name: &str| -> String {
        m.port_attrs.iter().filter(|(p, _, _)| p == name).map(|(_, k, v)| format!("    (* {k} = \"{v}\" *)\n")).collect()
    };
    for (d, used) in m.domains.iter().zip(m.used_domains.iter().chain(std::iter::repeat(&false))) {
        if *used {
            port_lines.push(format!("{}    input  wire {}", attrs(&d.clock), d.clock));
            port_lines.push(format!("{}    input  wire {}", attrs(&d.reset_n), d.reset_n));
        }
    }
    for &p in &m.ports {
        let s = m.signal(p);
        let dir = if s.kind == SignalKind::Input { "input " } else { "output" };
        port_lines.push(format!("{}    {dir} wire {}{}", attrs(&s.name), decl_ty(s.ty.width, s.ty.signed), s.name));
    }
    let _ = writeln!(out, "module {} (", m.name);
    let _ = writeln!(out, "{}", port_lines.join(",\n"));
    let _ = writeln!(out, ");");

    // ---- signal declarations
    let mut decls = String::new();
    for s in &m.signals {
        if s.kind == SignalKind::Input || s.output {
            continue;
        }
        let kw = match s.kind {
            SignalKind::Reg | SignalKind::MemRead => "reg ",
            _ => "wire",
        };
        let _ = writeln!(decls, "    {kw} {}{};", decl_ty(s.ty.width, s.ty.signed), s.name);
    }
    if !decls.is_empty() {
        let _ = writeln!(out, "\n    // Signals");
        out.push_str(&decls);
    }

    // ---- named constants (only those something reads)
    let mut params_used = vec![false; m.params.len()];
    for r in &m.regs {
        if let Some(p) = r.reset_name {
            params_used[p.0 as usize] = true;
        }
    }
    for (i, e) in m.exprs.iter().enumerate() {
        if let Op::Param(p) = e.op {
            if eu[i].iter().any(|&b| b) {
                params_used[p.0 as usize] = true;
            }
        }
    }
    if params_used.iter().any(|&u| u) {
        let _ = writeln!(out, "\n    // Named constants");
        for (p, _) in m.params.iter().zip(&params_used).filter(|(_, u)| **u) {
            let _ = writeln!(out, "    localparam {}{} = {}'d{};", range(p.width), p.name, p.width, p.value);
        }
    }

    // ---- memories
    for mem in &m.mems {
        let words = 1u64 << mem.addr_width;
        let _ = writeln!(out, "\n    // Memory `{}`: {} x {} bits ({} words used)", mem.name, words, mem.width, mem.depth);
        match mem.style {
            MemStyle::Auto => {}
            MemStyle::Block => {
                let _ = writeln!(out, "    (* ram_style = \"block\" *)");
            }
            MemStyle::Distributed => {
                let _ = writeln!(out, "    (* ram_style = \"distributed\" *)");
            }
        }
        let _ = writeln!(out, "    reg {}{} [0:{}];", range(mem.width), mem.name, words - 1);
    }

    // ---- temporaries
    let mut tmps = String::new();
    for (i, e) in m.exprs.iter().enumerate() {
        // nodes nothing reads are not emitted at all
        if matches!(e.op, Op::Sig(_) | Op::Const(_) | Op::Param(_)) || !eu[i].iter().any(|&b| b) {
            continue;
        }
        if let Op::Mul(a, b) = &e.op {
            let n = &em.names[i];
            // The operands are extended to the product's width, so the low
            // bits of an unsigned product are the signed product: above
            // 512 bits it is written unsigned (Verilator has no signed
            // multiplication wider than VL_MULS_MAX_WORDS = 16 words).
            let signed = e.ty.signed && e.ty.width <= 512;
            let _ = writeln!(tmps, "    wire {}{n}_a = {};", decl_ty(e.ty.width, signed), em.extend(*a, e.ty.width));
            let _ = writeln!(tmps, "    wire {}{n}_b = {};", decl_ty(e.ty.width, signed), em.extend(*b, e.ty.width));
        }
        let _ = writeln!(tmps, "    wire {}{} = {};", decl_ty(e.ty.width, e.ty.signed), em.names[i], em.rhs(i, e));
    }
    if !tmps.is_empty() {
        let _ = writeln!(out, "\n    // Datapath");
        out.push_str(&tmps);
    }

    // ---- assignments
    if !m.assigns.is_empty() {
        let _ = writeln!(out, "\n    // Assignments");
        for a in &m.assigns {
            let _ = writeln!(out, "    assign {} = {};", m.signal(a.target).name, em.operand(a.value));
        }
    }

    // ---- registers
    if !m.regs.is_empty() {
        let _ = writeln!(out, "\n    // Registers");
    }
    for r in &m.regs {
        let s = m.signal(r.q);
        let d = &m.domains[r.domain.0 as usize];
        let next = em.operand(r.next);
        let load = match r.enable {
            Some(en) => format!("if ({}) {} <= {};", em.operand(en), s.name, next),
            None => format!("{} <= {};", s.name, next),
        };
        match r.reset {
            Some(v) => {
                let _ = writeln!(out, "    always @(posedge {}) begin", d.clock);
                let value = match r.reset_name {
                    Some(p) => m.params[p.0 as usize].name.clone(),
                    None => literal(s.ty.width, s.ty.signed, v),
                };
                let _ = writeln!(out, "        if (!{}) {} <= {value};", d.reset_n, s.name);
                let _ = writeln!(out, "        else {load}");
                let _ = writeln!(out, "    end");
            }
            None => {
                let _ = writeln!(out, "    always @(posedge {}) {load}", d.clock);
            }
        }
    }

    // ---- memory ports
    for mem in &m.mems {
        if let Some(init) = &mem.init {
            let _ = writeln!(out, "\n    integer {}_i;", mem.name);
            let _ = writeln!(out, "    initial begin");
            let _ = writeln!(out, "        for ({0}_i = 0; {0}_i < {1}; {0}_i = {0}_i + 1) {0}[{0}_i] = {2};", mem.name, 1u64 << mem.addr_width, literal(mem.width, false, 0));
            for (i, v) in init.iter().enumerate() {
                let _ = writeln!(out, "        {}[{i}] = {};", mem.name, literal(mem.width, false, *v));
            }
            let _ = writeln!(out, "    end");
        }
        let clock = |port: u32| &m.domains[mem.ports[port as usize].domain.0 as usize].clock;
        let kind = |port: u32| mem.ports[port as usize].kind;
        // The write of a port, at `indent`; with byte lanes, UG901's
        // byte-write-enable template unrolled; `fwd`: the read data that a
        // write-first port's write also sets.
        let write = |out: &mut String, w: &crate::ir::WritePort, indent: &str, fwd: Option<&str>| {
            let (en, addr) = (em.operand(w.enable), em.operand(w.addr));
            let fwd_all = fwd.map(|q| format!(" {q} <= {};", em.operand(w.data))).unwrap_or_default();
            match w.strobe {
                None if fwd.is_none() => {
                    let _ = writeln!(out, "{indent}if ({en}) {}[{addr}] <= {};", mem.name, em.operand(w.data));
                }
                None => {
                    let _ = writeln!(out, "{indent}if ({en}) begin {}[{addr}] <= {};{fwd_all} end", mem.name, em.operand(w.data));
                }
                Some(st) => {
                    let _ = writeln!(out, "{indent}if ({en}) begin");
                    for lane in 0..mem.width / 8 {
                        let (hi, lo) = (lane * 8 + 7, lane * 8);
                        let d = em.part(w.data, lo, 8);
                        let f = fwd.map(|q| format!(" {q}[{hi}:{lo}] <= {d};")).unwrap_or_default();
                        let _ = writeln!(
                            out,
                            "{indent}    if ({}) begin {}[{addr}][{hi}:{lo}] <= {d};{f} end",
                            em.bit(st, lane),
                            mem.name
                        );
                    }
                    let _ = writeln!(out, "{indent}end");
                }
            }
        };
        for w in mem.writes.iter().filter(|w| kind(w.port) != PortKind::ReadWrite) {
            let _ = writeln!(out, "    always @(posedge {}) begin", clock(w.port));
            write(&mut out, w, "        ", None);
            let _ = writeln!(out, "    end");
        }
        for r in mem.reads.iter().filter(|r| kind(r.port) != PortKind::ReadWrite) {
            let _ = writeln!(out, "    always @(posedge {}) begin", clock(r.port));
            let _ = writeln!(out, "        if ({}) {} <= {}[{}];", em.operand(r.enable), m.signal(r.data).name, mem.name, em.operand(r.addr));
            let _ = writeln!(out, "    end");
        }
        // Read-write ports (true dual port): UG901's template, one process
        // per port, read-first or write-first.
        for (i, p) in mem.ports.iter().enumerate().filter(|(_, p)| p.kind == PortKind::ReadWrite) {
            let r = mem.reads.iter().find(|r| r.port as usize == i);
            let w = mem.writes.iter().find(|w| w.port as usize == i);
            let (Some(r), Some(w)) = (r, w) else { continue };
            let q = &m.signal(r.data).name;
            let mode = match p.mode {
                ReadMode::ReadFirst => "read-first",
                ReadMode::WriteFirst => "write-first",
            };
            let _ = writeln!(out, "    // port `{}`: read-write, {mode}", p.name);
            let _ = writeln!(out, "    always @(posedge {}) begin", clock(r.port));
            let _ = writeln!(out, "        if ({}) {q} <= {}[{}];", em.operand(r.enable), mem.name, em.operand(r.addr));
            write(&mut out, w, "        ", (p.mode == ReadMode::WriteFirst).then_some(q.as_str()));
            let _ = writeln!(out, "    end");
        }
    }

    // ---- instances
    for inst in &m.instances {
        let _ = writeln!(out, "\n    {} {} (", inst.module_name, inst.name);
        let mut conns = vec![];
        if let Some(child) = design.modules.get(inst.module) {
            for (ci, pd) in inst.domains.iter().enumerate() {
                if !child.used_domains.get(ci).copied().unwrap_or(false) {
                    continue;
                }
                let (cd, d) = (&child.domains[ci], &m.domains[pd.0 as usize]);
                conns.push(format!("        .{}({})", cd.clock, d.clock));
                conns.push(format!("        .{}({})", cd.reset_n, d.reset_n));
            }
        }
        for (p, e) in &inst.inputs {
            conns.push(format!("        .{p}({})", em.operand(*e)));
        }
        for (p, s) in &inst.outputs {
            conns.push(format!("        .{p}({})", m.signal(*s).name));
        }
        let _ = writeln!(out, "{}", conns.join(",\n"));
        let _ = writeln!(out, "    );");
    }

    // ---- unused bits
    let mut sink: Vec<String> = vec![];
    let ranges = |used: &[bool]| -> Vec<(u32, u32)> {
        let mut v = vec![];
        let mut i = 0;
        while i < used.len() {
            if !used[i] {
                let lo = i;
                while i < used.len() && !used[i] {
                    i += 1;
                }
                v.push((lo as u32, (i - lo) as u32));
            } else {
                i += 1;
            }
        }
        v
    };
    for (i, s) in m.signals.iter().enumerate() {
        for (lo, w) in ranges(&su[i]) {
            sink.push(if s.ty.width == 1 {
                s.name.clone()
            } else if w == 1 {
                format!("{}[{lo}]", s.name)
            } else {
                format!("{}[{}:{lo}]", s.name, lo + w - 1)
            });
        }
    }
    for (i, e) in m.exprs.iter().enumerate() {
        if matches!(e.op, Op::Sig(_) | Op::Const(_) | Op::Param(_)) || !eu[i].iter().any(|&b| b) {
            continue;
        }
        for (lo, w) in ranges(&eu[i]) {
            sink.push(em.part(ExprId(i as u32), lo, w));
        }
    }
    // domains' resets that no register uses
    for (d, used) in m.domains.iter().zip(m.used_domains.iter()) {
        let resets_used = m.regs.iter().any(|r| r.reset.is_some() && &m.domains[r.domain.0 as usize] == d)
            || m.instances.iter().any(|i| i.domains.iter().any(|x| &m.domains[x.0 as usize] == d));
        let clock_used = !m.regs.is_empty() || !m.mems.is_empty() || !m.instances.is_empty();
        if *used && !resets_used {
            sink.push(d.reset_n.clone());
        }
        if *used && !clock_used {
            sink.push(d.clock.clone());
        }
    }
    if !sink.is_empty() {
        let _ = writeln!(out, "\n    // Bits nothing reads, gathered so that lint has nothing to report");
        let _ = writeln!(out, "    wire unused_bits = &{{1'b0, {}}};", sink.join(", "));
    }

    let _ = writeln!(out, "endmodule");
    let _ = writeln!(out, "`default_nettype wire");
    out
}
