//! An AXI4-Lite slave serving a [`RegMap`]: the ports `s_axi_<name>_*` as
//! Vivado's IP integrator infers them (`awaddr`, `awprot`, `awvalid`,
//! `awready`, `wdata`, `wstrb`, `wvalid`, `wready`, `bresp`, `bvalid`,
//! `bready`, `araddr`, `arprot`, `arvalid`, `arready`, `rdata`, `rresp`,
//! `rvalid`, `rready`; 32-bit data, `addr_bits` address bits), and the
//! interrupt level for the top's `irq` port (`interrupt` is a word
//! Verilator rejects).
//!
//! # Guarantee
//!
//! * Write: the address and the data are taken independently (each into a
//!   one-entry holding register, `awready` / `wready` 1 while it is empty),
//!   in either order or in one clock; the write is done in the clock after
//!   both are held and no response waits, then `bvalid` rises with `bresp`
//!   `OKAY` (0), or `SLVERR` (2) for an address outside every register and
//!   window or a window write without all four strobes (which writes
//!   nothing). `bvalid` and `bresp` are registers held until `bready`.
//! * Read: `arready` is 1 while no read is in progress; a register's value
//!   is sampled in the clock after the address handshake and `rvalid` rises
//!   in the next (a window's word one clock later, and later still while a
//!   window write holds the window's port); `rresp` is `OKAY`, or `SLVERR`
//!   with `rdata` 0 outside the map. `rvalid`, `rdata`, `rresp` are
//!   registers held until `rready`. One read and one write are in flight at
//!   most; responses come in request order (trivially).
//! * Registers behave as their [`Access`] says; `awprot` and `arprot` are
//!   ignored. Every output is a register or a function of registers only:
//!   no combinational path from an input of the bus to an output of it.
//! * The design's side: [`LiteSlave::field`] gives a read-write field's
//!   value, a pulse field's one-clock pulse and a sticky field's state;
//!   [`LiteSlave::drive`] sets a read-only field's value or a sticky
//!   field's event (every one must be driven); a window is a memory port
//!   ([`WindowPort`]) whose read data the design assigns, one clock after
//!   `en`.

use crate::blocks::regmap::{Access, RegMap, Register};
use crate::module::{ModuleBuilder, Sig};
use crate::ty::Ty;
use crate::value::{concat, mux, Val};

/// `bresp` / `rresp` values.
pub const OKAY: u128 = 0;
/// The response to an address outside the map.
pub const SLVERR: u128 = 2;

/// A window's memory port (one port: a write and a read never share a
/// clock).
pub struct WindowPort {
    /// 1: access the word at `addr` in this clock.
    pub en: Val,
    /// 1: the access writes `wdata`.
    pub we: Val,
    /// The word index in the window.
    pub addr: Val,
    /// The word written.
    pub wdata: Val,
    /// The word read, one clock after `en` (assigned by the design).
    pub rdata: Sig,
}

/// The slave's design side (see the [module doc](self)).
pub struct LiteSlave {
    fields: Vec<(String, Val)>,
    inputs: Vec<(String, Sig)>,
    /// The window's port, when the map has a window.
    pub window: Option<WindowPort>,
    /// The OR of the sticky bits of the interrupt fields.
    pub interrupt: Val,
}

impl LiteSlave {
    /// The value of field `reg.field` (read-write, pulse or sticky).
    #[track_caller]
    pub fn field(&self, path: &str) -> Val {
        match self.fields.iter().find(|(n, _)| n == path) {
            Some((_, v)) => v.clone(),
            None => panic!("the register map has no read-write, pulse or sticky field `{path}`"),
        }
    }

    /// Drives read-only field `reg.field`'s value or sticky field
    /// `reg.field`'s event with `v` (at most the field's width).
    #[track_caller]
    pub fn drive(&self, m: &mut ModuleBuilder, path: &str, v: &Val) {
        match self.inputs.iter().find(|(n, _)| n == path) {
            Some((_, s)) => m.assign(s, v),
            None => m.error(format!("the register map has no read-only or sticky field `{path}`")),
        }
    }
}

fn bit(v: bool) -> Val {
    Val::uint(1, u128::from(v))
}

/// The next value of a read-write field of `r` under a write `hit` with
/// `wdata` and `wstrb`, byte by byte.
fn rw_next(old: &Val, lsb: u32, width: u32, hit: &Val, wdata: &Val, wstrb: &Val) -> Val {
    let mut parts = vec![];
    let mut i = 0;
    while i < width {
        let abs = lsb + i;
        let byte = abs / 8;
        let end = ((byte + 1) * 8).min(lsb + width);
        let n = end - abs;
        let en = hit & &wstrb.bit(byte);
        parts.push(mux(&en, &wdata.bits(abs, n), &old.bits(i, n)));
        i += n;
    }
    parts.reverse();
    concat(&parts)
}

/// The AXI4-Lite slave of `map` on ports `s_axi_<name>_*` and `interrupt`
/// (see the [module doc](self)).
#[track_caller]
pub fn axi_lite_slave(m: &mut ModuleBuilder, name: &str, map: &RegMap) -> LiteSlave {
    if let Some(e) = map.check() {
        m.error(e);
    }
    let p = format!("s_axi_{name}");
    let aw = map.addr_bits;
    let awaddr = m.input(&format!("{p}_awaddr"), Ty::u(aw));
    let awprot = m.input(&format!("{p}_awprot"), Ty::u(3));
    let awvalid = m.input(&format!("{p}_awvalid"), Ty::bit());
    let awready = m.output(&format!("{p}_awready"), Ty::bit());
    let wdata_in = m.input(&format!("{p}_wdata"), Ty::u(32));
    let wstrb_in = m.input(&format!("{p}_wstrb"), Ty::u(4));
    let wvalid = m.input(&format!("{p}_wvalid"), Ty::bit());
    let wready = m.output(&format!("{p}_wready"), Ty::bit());
    let bresp_o = m.output(&format!("{p}_bresp"), Ty::u(2));
    let bvalid_o = m.output(&format!("{p}_bvalid"), Ty::bit());
    let bready = m.input(&format!("{p}_bready"), Ty::bit());
    let araddr = m.input(&format!("{p}_araddr"), Ty::u(aw));
    let arprot = m.input(&format!("{p}_arprot"), Ty::u(3));
    let arvalid = m.input(&format!("{p}_arvalid"), Ty::bit());
    let arready = m.output(&format!("{p}_arready"), Ty::bit());
    let rdata_o = m.output(&format!("{p}_rdata"), Ty::u(32));
    let rresp_o = m.output(&format!("{p}_rresp"), Ty::u(2));
    let rvalid_o = m.output(&format!("{p}_rvalid"), Ty::bit());
    let rready = m.input(&format!("{p}_rready"), Ty::bit());
    m.unread(&awprot);
    m.unread(&arprot);

    // ---- write channel
    let aw_full = m.reg(&format!("{name}_aw_full"), Ty::bit(), Some(0));
    let aw_addr = m.reg(&format!("{name}_aw_addr"), Ty::u(aw), Some(0));
    let w_full = m.reg(&format!("{name}_w_full"), Ty::bit(), Some(0));
    let w_data = m.reg(&format!("{name}_w_data"), Ty::u(32), Some(0));
    let w_strb = m.reg(&format!("{name}_w_strb"), Ty::u(4), Some(0));
    let bvalid = m.reg(&format!("{name}_bvalid"), Ty::bit(), Some(0));
    let bresp = m.reg(&format!("{name}_bresp"), Ty::u(2), Some(0));
    let aw_fire = &awvalid & &!aw_full.q();
    let w_fire = &wvalid & &!w_full.q();
    let do_write = m.name(&format!("{name}_do_write"), &(&(&aw_full.q() & &w_full.q()) & &!bvalid.q()));
    let (wd, ws) = (w_data.q(), w_strb.q());
    let word_of = |a: &Val| a.bits(2, aw - 2);
    let hits = |a: &Val, r: &Register| word_of(a).equals(&Val::uint(aw - 2, u128::from(r.offset >> 2)));
    let in_window = |a: &Val| -> Val {
        match map.windows.first() {
            Some(w) => {
                let k = w.words.trailing_zeros() + 2; // byte bits inside the window
                if k >= aw {
                    bit(true)
                } else {
                    a.bits(k, aw - k).equals(&Val::uint(aw - k, u128::from(w.offset >> k)))
                }
            }
            None => bit(false),
        }
    };
    let w_mapped = map.registers.iter().fold(in_window(&aw_addr.q()), |acc, r| &acc | &hits(&aw_addr.q(), r));
    let w_win = in_window(&aw_addr.q());
    let full_strb = ws.equals(&Val::uint(4, 0xf));
    let w_ok = &w_mapped & &(&!&w_win | &full_strb);
    m.when(&aw_fire, |m| {
        m.set(&aw_full, &bit(true));
        m.set(&aw_addr, &awaddr);
    });
    m.when(&w_fire, |m| {
        m.set(&w_full, &bit(true));
        m.set(&w_data, &wdata_in);
        m.set(&w_strb, &wstrb_in);
    });
    m.when(&do_write, |m| {
        m.set(&aw_full, &bit(false));
        m.set(&w_full, &bit(false));
        m.set(&bvalid, &bit(true));
        m.set(&bresp, &mux(&w_ok, &Val::uint(2, OKAY), &Val::uint(2, SLVERR)));
    })
    .elsewhen(&(&bvalid.q() & &bready), |m| m.set(&bvalid, &bit(false)));
    m.assign(&awready, &!aw_full.q());
    m.assign(&wready, &!w_full.q());
    m.assign(&bvalid_o, &bvalid.q());
    m.assign(&bresp_o, &bresp.q());

    // ---- the registers
    let mut fields = vec![];
    let mut inputs = vec![];
    let mut read_values: Vec<(&Register, Val)> = vec![];
    let mut irq = bit(false);
    for r in &map.registers {
        let hit = &do_write & &hits(&aw_addr.q(), r);
        let mut value = Val::uint(32, 0);
        for f in &r.fields {
            let path = format!("{}.{}", r.name, f.name);
            let rn = format!("{}_{}_{}", name, r.name, f.name);
            let placed = |v: &Val| -> Val {
                let mut parts = vec![];
                if f.lsb + f.width < 32 {
                    parts.push(Val::uint(32 - f.lsb - f.width, 0));
                }
                parts.push(v.clone());
                if f.lsb > 0 {
                    parts.push(Val::uint(f.lsb, 0));
                }
                concat(&parts)
            };
            let written_ones = |m: &mut ModuleBuilder| -> Val {
                // the field's bits written as 1 under their strobes
                let ones = rw_next(&Val::uint(f.width, 0), f.lsb, f.width, &hit, &wd, &ws);
                m.name(&format!("{rn}_w1"), &ones)
            };
            match r.access {
                Access::ReadWrite => {
                    let reg = m.reg(&rn, Ty::u(f.width), Some(i128::from(f.reset)));
                    m.set_next(&reg, &rw_next(&reg.q(), f.lsb, f.width, &hit, &wd, &ws));
                    value = &value | &placed(&reg.q());
                    fields.push((path, reg.q()));
                }
                Access::ReadOnly => {
                    let s = m.wire(&format!("{rn}_in"), Ty::u(f.width));
                    value = &value | &placed(&s.v());
                    inputs.push((path, s));
                }
                Access::Pulse => {
                    let ones = written_ones(m);
                    let reg = m.reg(&rn, Ty::u(f.width), Some(0));
                    m.set_next(&reg, &ones);
                    fields.push((path, reg.q()));
                }
                Access::Sticky => {
                    let ones = written_ones(m);
                    let ev = m.wire(&format!("{rn}_event"), Ty::u(f.width));
                    let reg = m.reg(&rn, Ty::u(f.width), Some(0));
                    m.set_next(&reg, &(&ev.v() | &(&reg.q() & &!&ones)));
                    value = &value | &placed(&reg.q());
                    if f.interrupt {
                        irq = &irq | &reg.q().any();
                    }
                    fields.push((path.clone(), reg.q()));
                    inputs.push((path, ev));
                }
            }
        }
        read_values.push((r, value));
    }

    // ---- read channel
    let ar_pending = m.reg(&format!("{name}_ar_pending"), Ty::bit(), Some(0));
    let ar_addr = m.reg(&format!("{name}_ar_addr"), Ty::u(aw), Some(0));
    let win_wait = m.reg(&format!("{name}_win_wait"), Ty::bit(), Some(0));
    let rvalid = m.reg(&format!("{name}_rvalid"), Ty::bit(), Some(0));
    let rdata = m.reg(&format!("{name}_rdata"), Ty::u(32), Some(0));
    let rresp = m.reg(&format!("{name}_rresp"), Ty::u(2), Some(0));
    let busy = &(&ar_pending.q() | &win_wait.q()) | &rvalid.q();
    let ar_fire = &arvalid & &!&busy;
    let ra = ar_addr.q();
    let r_win = in_window(&ra);
    let mut reg_value = Val::uint(32, 0);
    let mut r_hit_any = bit(false);
    for (r, v) in &read_values {
        let h = hits(&ra, r);
        reg_value = mux(&h, v, &reg_value);
        r_hit_any = &r_hit_any | &h;
    }
    // the window: its port is the write's in a clock that writes it
    let window = map.windows.first().map(|w| {
        let k = w.words.trailing_zeros();
        let rdata_w = m.wire(&format!("{name}_{}_rdata", w.name), Ty::u(32));
        let win_we = &(&do_write & &w_win) & &full_strb;
        let rd_en = &(&ar_pending.q() & &r_win) & &!&win_we;
        let word = |a: &Val| if k == 0 { Val::uint(1, 0) } else { a.bits(2, k) };
        let addr = mux(&win_we, &word(&aw_addr.q()), &word(&ra));
        (WindowPort { en: &win_we | &rd_en, we: win_we.clone(), addr, wdata: wd.clone(), rdata: rdata_w }, rd_en)
    });
    let rd_en = window.as_ref().map_or(bit(false), |(_, e)| e.clone());
    let reg_read = &ar_pending.q() & &!&r_win;
    m.when(&ar_fire, |m| {
        m.set(&ar_pending, &bit(true));
        m.set(&ar_addr, &araddr);
    });
    m.when(&reg_read, |m| {
        m.set(&ar_pending, &bit(false));
        m.set(&rvalid, &bit(true));
        m.set(&rdata, &mux(&r_hit_any, &reg_value, &Val::uint(32, 0)));
        m.set(&rresp, &mux(&r_hit_any, &Val::uint(2, OKAY), &Val::uint(2, SLVERR)));
    });
    m.when(&rd_en, |m| {
        m.set(&ar_pending, &bit(false));
        m.set(&win_wait, &bit(true));
    });
    if let Some((port, _)) = &window {
        let rd = port.rdata.v();
        m.when(&win_wait.q(), |m| {
            m.set(&win_wait, &bit(false));
            m.set(&rvalid, &bit(true));
            m.set(&rdata, &rd);
            m.set(&rresp, &Val::uint(2, OKAY));
        });
    }
    m.when(&(&rvalid.q() & &rready), |m| m.set(&rvalid, &bit(false)));
    m.assign(&arready, &!&busy);
    m.assign(&rvalid_o, &rvalid.q());
    m.assign(&rdata_o, &rdata.q());
    m.assign(&rresp_o, &rresp.q());
    let irq_q = m.register(&format!("{name}_irq"), &irq, None, Some(0));
    LiteSlave { fields, inputs, window: window.map(|(p, _)| p), interrupt: irq_q }
}
