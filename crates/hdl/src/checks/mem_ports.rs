//! Memory ports: a memory has exactly the ports it declares
//! ([`crate::ir::Memory::ports`]).
//!
//! * every access ([`crate::ir::WritePort`], [`crate::ir::ReadPort`]) names a
//!   declared port, of a kind that allows it (no write on a read port, no
//!   read on a write port);
//! * a port has at most one writer and at most one reader;
//! * every declared port is used, and used fully: a read-write port has both
//!   its read and its write, at the same address;
//! * each port states a clock domain that exists; the ports of a memory with
//!   a read-write port (true dual port) share one domain, as the collision
//!   rules of [`crate::ir::ReadPort`] assume;
//! * a read latency is 1 or 2 (a write port's is 1); a latency-2 read has its
//!   output register, with no reset and no enable, in the port's domain;
//!   a write-first mode only on a read-write port.

use crate::error::Diagnostic;
use crate::ir::{Module, Op, PortKind, ReadMode};

/// Appends the diagnostics of `m`'s memory ports to `out`.
pub fn check(m: &Module, out: &mut Vec<Diagnostic>) {
    let err = |out: &mut Vec<Diagnostic>, loc, msg: String| out.push(Diagnostic::new(&m.name, loc, msg));
    for mem in &m.mems {
        let n = &mem.name;
        let np = mem.ports.len();
        let mut writers: Vec<Vec<usize>> = vec![vec![]; np];
        let mut readers: Vec<Vec<usize>> = vec![vec![]; np];
        for (k, w) in mem.writes.iter().enumerate() {
            match mem.ports.get(w.port as usize) {
                None => err(out, w.loc, format!("memory `{n}`: a write uses port #{}, which is not declared", w.port)),
                Some(p) if p.kind == PortKind::Read => {
                    err(out, w.loc, format!("memory `{n}`: a write uses port `{}`, which is declared read-only", p.name))
                }
                Some(_) => writers[w.port as usize].push(k),
            }
        }
        for (k, r) in mem.reads.iter().enumerate() {
            match mem.ports.get(r.port as usize) {
                None => err(out, r.loc, format!("memory `{n}`: a read uses port #{}, which is not declared", r.port)),
                Some(p) if p.kind == PortKind::Write => {
                    err(out, r.loc, format!("memory `{n}`: a read uses port `{}`, which is declared write-only", p.name))
                }
                Some(_) => readers[r.port as usize].push(k),
            }
        }
        let tdp = mem.ports.iter().any(|p| p.kind == PortKind::ReadWrite);
        for (i, p) in mem.ports.iter().enumerate() {
            let pn = &p.name;
            if writers[i].len() > 1 {
                let at = mem.writes[writers[i][1]].loc;
                err(out, at, format!("memory `{n}`: port `{pn}` has {} writers (one at most)", writers[i].len()));
            }
            if readers[i].len() > 1 {
                let at = mem.reads[readers[i][1]].loc;
                err(out, at, format!("memory `{n}`: port `{pn}` has {} readers (one at most)", readers[i].len()));
            }
            let (w, r) = (!writers[i].is_empty(), !readers[i].is_empty());
            let missing = match p.kind {
                PortKind::Read if !r => Some("is never read"),
                PortKind::Write if !w => Some("is never written"),
                PortKind::ReadWrite if !r && !w => Some("is never used"),
                PortKind::ReadWrite if !r => Some("is a read-write port that is never read"),
                PortKind::ReadWrite if !w => Some("is a read-write port that is never written"),
                _ => None,
            };
            if let Some(what) = missing {
                err(out, p.loc, format!("memory `{n}`: declared port `{pn}` {what}"));
            }
            if p.kind == PortKind::ReadWrite && w && r {
                let (wa, ra) = (mem.writes[writers[i][0]].addr, mem.reads[readers[i][0]].addr);
                if wa != ra {
                    err(out, p.loc, format!("memory `{n}`: read-write port `{pn}` reads and writes at different addresses"));
                }
            }
            if p.domain.0 as usize >= m.domains.len() {
                err(out, p.loc, format!("memory `{n}`: port `{pn}` is in clock domain #{}, which does not exist", p.domain.0));
            }
            if tdp && p.domain != mem.ports[0].domain {
                err(
                    out,
                    p.loc,
                    format!("memory `{n}`: true dual-port memory with port `{pn}` in another clock domain than `{}`", mem.ports[0].name),
                );
            }
            if !(1..=2).contains(&p.latency) || (p.kind == PortKind::Write && p.latency != 1) {
                err(out, p.loc, format!("memory `{n}`: port `{pn}` has read latency {} (1 or 2; 1 for a write port)", p.latency));
            }
            if p.mode == ReadMode::WriteFirst && p.kind != PortKind::ReadWrite {
                err(out, p.loc, format!("memory `{n}`: port `{pn}` is write-first but not a read-write port"));
            }
            if p.latency == 2 {
                for &k in &readers[i] {
                    let data = mem.reads[k].data;
                    let ok = m.regs.iter().any(|g| {
                        g.enable.is_none()
                            && g.reset.is_none()
                            && g.domain == p.domain
                            && matches!(m.exprs.get(g.next.0 as usize).map(|e| &e.op), Some(Op::Sig(s)) if *s == data)
                    });
                    if !ok {
                        err(
                            out,
                            mem.reads[k].loc,
                            format!("memory `{n}`: port `{pn}` has latency 2 but its read data has no output register"),
                        );
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::ir::{PortKind, ReadMode};
    use crate::{ModuleBuilder, Ty, WriteAccess};

    fn errors(m: ModuleBuilder) -> Vec<String> {
        match m.finish() {
            Ok(_) => vec![],
            Err(e) => e.diagnostics.iter().map(|d| d.to_string()).collect(),
        }
    }

    #[test]
    fn unused_declared_port() {
        let mut m = ModuleBuilder::new("t");
        let a = m.input("a", Ty::u(4));
        let mem = m.memory("mem", Ty::u(8), 16);
        let r = m.mem_port(&mem, "rd", PortKind::Read, crate::ir::DomainId(0), 1, ReadMode::ReadFirst);
        let _w = m.mem_port(&mem, "wr", PortKind::Write, crate::ir::DomainId(0), 1, ReadMode::ReadFirst);
        let q = m.port_read(&r, "q", &crate::Val::uint(1, 1), &a);
        m.output_val("y", &q);
        let e = errors(m);
        assert!(e.iter().any(|d| d.contains("declared port `wr` is never written")), "{e:?}");
    }

    #[test]
    fn write_on_a_read_port_and_two_writers() {
        let mut m = ModuleBuilder::new("t");
        let a = m.input("a", Ty::u(4));
        let d = m.input("d", Ty::u(8));
        let en = m.input("en", Ty::bit());
        let mem = m.memory("mem", Ty::u(8), 16);
        let r = m.mem_port(&mem, "rd", PortKind::Read, crate::ir::DomainId(0), 1, ReadMode::ReadFirst);
        let w = m.mem_port(&mem, "wr", PortKind::Write, crate::ir::DomainId(0), 1, ReadMode::ReadFirst);
        let q = m.port_read(&r, "q", &en, &a);
        m.output_val("y", &q);
        m.port_write(&w, &a, WriteAccess { enable: &en, data: &d, strobe: None });
        m.port_write(&w, &a, WriteAccess { enable: &en, data: &d, strobe: None });
        m.port_write(&r, &a, WriteAccess { enable: &en, data: &d, strobe: None });
        let e = errors(m);
        assert!(e.iter().any(|d| d.contains("port `wr` has 2 writers")), "{e:?}");
        assert!(e.iter().any(|d| d.contains("port `rd`, which is declared read-only")), "{e:?}");
        // at the caller's line (this file)
        assert!(e.iter().all(|d| d.contains("mem_ports.rs")), "{e:?}");
    }

    #[test]
    fn write_first_needs_a_read_write_port_and_latency_is_1_or_2() {
        let mut m = ModuleBuilder::new("t");
        let a = m.input("a", Ty::u(4));
        let mem = m.memory("mem", Ty::u(8), 16);
        let r = m.mem_port(&mem, "rd", PortKind::Read, crate::ir::DomainId(0), 3, ReadMode::WriteFirst);
        let q = m.port_read(&r, "q", &crate::Val::uint(1, 1), &a);
        m.output_val("y", &q);
        let e = errors(m);
        assert!(e.iter().any(|d| d.contains("read latency 3")), "{e:?}");
    }

    #[test]
    fn true_dual_port_in_two_domains() {
        let mut m = ModuleBuilder::new("t");
        let d2 = m.domain("bclk", "bresetn");
        let a = m.input("a", Ty::u(4));
        let d = m.input("d", Ty::u(8));
        let en = m.input("en", Ty::bit());
        let mem = m.memory("mem", Ty::u(8), 16);
        let pa = m.mem_port(&mem, "a", PortKind::ReadWrite, crate::ir::DomainId(0), 1, ReadMode::ReadFirst);
        let pb = m.mem_port(&mem, "b", PortKind::ReadWrite, d2, 1, ReadMode::ReadFirst);
        let qa = m.port_read_write(&pa, "qa", &en, &a, WriteAccess { enable: &en, data: &d, strobe: None });
        let qb = m.port_read_write(&pb, "qb", &en, &a, WriteAccess { enable: &en, data: &d, strobe: None });
        m.output_val("ya", &qa);
        m.output_val("yb", &qb);
        let e = errors(m);
        assert!(e.iter().any(|d| d.contains("port `b` in another clock domain")), "{e:?}");
    }
}
