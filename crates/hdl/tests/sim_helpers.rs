//! Hand-built IR for the simulator and check tests (included by the
//! `sim_*.rs` and `checks_*.rs` tests with `#[path]`; this file is also its
//! own, empty, test target). Independent of the DSL builder on purpose.
#![allow(dead_code)]

use slamhdl_hdl::ir::*;

/// The caller's location.
#[track_caller]
pub fn loc() -> SrcLoc {
    SrcLoc::caller()
}

/// A module under construction, with the default domain `aclk` / `aresetn`.
pub struct MB {
    pub m: Module,
}

impl MB {
    pub fn new(name: &str) -> MB {
        MB {
            m: Module {
                name: name.to_string(),
                domains: vec![Domain { clock: "aclk".into(), reset_n: "aresetn".into() }],
                used_domains: vec![true],
                ..Module::default()
            },
        }
    }

    /// A module without domains (purely combinational).
    pub fn comb(name: &str) -> MB {
        MB { m: Module { name: name.to_string(), ..Module::default() } }
    }

    #[track_caller]
    fn signal(&mut self, name: &str, ty: BitTy, kind: SignalKind, output: bool) -> SignalId {
        self.m.signals.push(Signal { name: name.into(), ty, frac: 0, kind, output, loc: loc() });
        SignalId(self.m.signals.len() as u32 - 1)
    }

    #[track_caller]
    pub fn input(&mut self, name: &str, ty: BitTy) -> SignalId {
        let s = self.signal(name, ty, SignalKind::Input, false);
        self.m.ports.push(s);
        s
    }
    #[track_caller]
    pub fn output(&mut self, name: &str, ty: BitTy) -> SignalId {
        let s = self.signal(name, ty, SignalKind::Wire, true);
        self.m.ports.push(s);
        s
    }
    #[track_caller]
    pub fn wire(&mut self, name: &str, ty: BitTy) -> SignalId {
        self.signal(name, ty, SignalKind::Wire, false)
    }
    #[track_caller]
    pub fn reg_signal(&mut self, name: &str, ty: BitTy) -> SignalId {
        self.signal(name, ty, SignalKind::Reg, false)
    }
    #[track_caller]
    pub fn memread_signal(&mut self, name: &str, ty: BitTy) -> SignalId {
        self.signal(name, ty, SignalKind::MemRead, false)
    }
    #[track_caller]
    pub fn inst_out_signal(&mut self, name: &str, ty: BitTy) -> SignalId {
        self.signal(name, ty, SignalKind::InstanceOutput, false)
    }

    /// A node.
    #[track_caller]
    pub fn e(&mut self, op: Op, ty: BitTy) -> ExprId {
        self.m.exprs.push(Expr { op, ty, loc: loc() });
        ExprId(self.m.exprs.len() as u32 - 1)
    }
    pub fn ty(&self, e: ExprId) -> BitTy {
        self.m.exprs[e.0 as usize].ty
    }
    #[track_caller]
    pub fn sig(&mut self, s: SignalId) -> ExprId {
        let ty = self.m.signals[s.0 as usize].ty;
        self.e(Op::Sig(s), ty)
    }
    #[track_caller]
    pub fn k(&mut self, v: u128, ty: BitTy) -> ExprId {
        self.e(Op::Const(v), ty)
    }
    /// Same-type binary operator.
    #[track_caller]
    pub fn bin(&mut self, f: fn(ExprId, ExprId) -> Op, a: ExprId, b: ExprId) -> ExprId {
        let ty = self.ty(a);
        self.e(f(a, b), ty)
    }
    #[track_caller]
    pub fn cmp(&mut self, op: CmpOp, a: ExprId, b: ExprId) -> ExprId {
        self.e(Op::Cmp(op, a, b), BitTy::u(1))
    }
    #[track_caller]
    pub fn mux(&mut self, s: ExprId, a: ExprId, b: ExprId) -> ExprId {
        let ty = self.ty(a);
        self.e(Op::Mux(s, a, b), ty)
    }
    #[track_caller]
    pub fn assign(&mut self, target: SignalId, value: ExprId) {
        self.m.assigns.push(Assign { target, value, loc: loc() });
    }
    /// An output port driven by `value`.
    #[track_caller]
    pub fn out(&mut self, name: &str, value: ExprId) -> SignalId {
        let ty = self.ty(value);
        let s = self.output(name, ty);
        self.assign(s, value);
        s
    }
    #[track_caller]
    pub fn register(&mut self, q: SignalId, next: ExprId, enable: Option<ExprId>, reset: Option<u128>) {
        self.m.regs.push(Register { q, domain: DomainId(0), next, enable, reset, reset_name: None, loc: loc() });
    }
    pub fn finish(self) -> Module {
        self.m
    }
}

/// Address width of a memory of `depth` words.
pub fn addr_width(depth: u32) -> u32 {
    (32 - (depth.max(2) - 1).leading_zeros()).max(1)
}

/// A design of these modules (the top last).
pub fn design(modules: Vec<Module>) -> Design {
    Design { modules, ..Default::default() }
}

/// The two ports of a simple dual-port memory in domain 0: write port 0
/// (`w`) and read port 1 (`r`, latency 1).
pub fn sdp_ports() -> Vec<MemPort> {
    let port = |name: &str, kind| MemPort { name: name.into(), kind, domain: DomainId(0), latency: 1, mode: ReadMode::ReadFirst, loc: loc() };
    vec![port("w", PortKind::Write), port("r", PortKind::Read)]
}
