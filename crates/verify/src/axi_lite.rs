//! The AXI4-Lite slave (`slamhdl_hdl::blocks::axi_lite`) on the stream
//! bench: a test register map with every access kind and a window, its
//! slave in `t_lite_dut`, and the bench top `t_lite_bench`, which puts the
//! five channels on stream ports (AW, W and AR in, B and R out, so that the
//! bench's random idle and stall cycles give random VALID/READY timing,
//! back to back and overlapping), lets through at most `wr_limit` writes
//! and `rd_limit` reads (so that the script orders phases of writes and
//! reads deterministically), and watches the slave's side of the bus with a
//! protocol monitor, described in the DSL like the slave so that every
//! engine runs the same checks. A fault ([`Fault`]) can be put between the
//! slave and the monitor: a slave broken in one way.
//!
//! The monitor's rules (bit `k` of the sticky `violation` output):
//!
//! 0. `BVALID` only while a write's address and data have both been
//!    handshaken and not yet answered (AMBA AXI4-Lite, A3.3.1 as for AXI4:
//!    the slave waits for AWVALID, AWREADY, WVALID and WREADY).
//! 1. `RVALID` only while a read's address has been handshaken and not yet
//!    answered.
//! 2. Once `BVALID` is 1 it stays 1 with `BRESP` unchanged until `BREADY`
//!    (A3.2.1).
//! 3. Once `RVALID` is 1 it stays 1 with `RDATA` and `RRESP` unchanged
//!    until `RREADY`.
//! 4. No `EXOKAY` (`0b01`) response: AXI4-Lite has no exclusive access
//!    (B1.1.1).
//! 5. Every VALID of the slave is 0 in the first clock after reset (A3.1.2).
//!
//! [`LiteModel`] is the reference: the map's rules in plain Rust.

use slamhdl_cosim::control::{ControlScript, Step};
use slamhdl_cosim::{Beat, StreamVectors, TbSpec};
use slamhdl_hdl::blocks::axi_lite::{axi_lite_slave, OKAY, SLVERR};
use slamhdl_hdl::blocks::regmap::{Access, RegField, RegMap, Register, Window};
use slamhdl_hdl::blocks::stream::{stream_in, stream_out, Field, Stream};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{mux, ModuleBuilder, Ty, Val};

use crate::dsl::TestDesign;

/// Address bits of the test map (1 KiB).
pub const ADDR_BITS: u32 = 10;
/// The identifier register's value.
pub const ID: u32 = 0x5a17_0001;
/// Words of the window.
pub const WINDOW_WORDS: u32 = 64;
/// The window's byte offset.
pub const WINDOW_OFFSET: u32 = 0x200;

/// The test register map: every access kind, fields with resets, and a
/// window.
pub fn test_map() -> RegMap {
    RegMap {
        name: "t_lite".into(),
        addr_bits: ADDR_BITS,
        registers: vec![
            Register::single("id", 0x00, Access::ReadOnly, 32, "identifier"),
            Register {
                name: "control".into(),
                offset: 0x04,
                access: Access::ReadWrite,
                fields: vec![
                    RegField::new("enable", 0, 1, "on").reset(1),
                    RegField::new("threshold", 8, 8, "a threshold").reset(20),
                    RegField::new("mode", 21, 5, "a mode across a byte boundary").reset(0x11),
                ],
                doc: "control".into(),
            },
            Register::single("scratch", 0x08, Access::ReadWrite, 32, "scratch"),
            Register::single("echo", 0x0c, Access::ReadOnly, 32, "scratch + 1"),
            Register {
                name: "command".into(),
                offset: 0x10,
                access: Access::Pulse,
                fields: vec![RegField::new("start", 0, 1, "start"), RegField::new("clear", 9, 1, "clear")],
                doc: "commands".into(),
            },
            Register::single("pulses", 0x14, Access::ReadOnly, 32, "start pulses (15:0) and clear pulses (31:16) counted"),
            Register {
                name: "status".into(),
                offset: 0x18,
                access: Access::Sticky,
                fields: vec![RegField::new("done", 0, 1, "done").interrupt(), RegField::new("errors", 4, 4, "errors")],
                doc: "sticky status".into(),
            },
        ],
        windows: vec![Window { name: "ram".into(), offset: WINDOW_OFFSET, words: WINDOW_WORDS, doc: "a RAM".into() }],
    }
}

/// The DUT: the slave of [`test_map`] with its design side (`echo`, the
/// pulse counters, the sticky events from the input `event`, the window on
/// a RAM) and the interrupt output `irq`.
pub fn dut() -> Design {
    let mut m = ModuleBuilder::new("t_lite_dut");
    let event = m.input("events", Ty::u(5));
    let s = axi_lite_slave(&mut m, "control", &test_map());
    s.drive(&mut m, "id.id", &Val::uint(32, u128::from(ID)));
    let echo = (&s.field("scratch.scratch") + &Val::uint(1, 1)).bits(0, 32);
    s.drive(&mut m, "echo.echo", &echo);
    let starts = m.reg("starts", Ty::u(16), Some(0));
    let clears = m.reg("clears", Ty::u(16), Some(0));
    let inc = |v: &Val| (v + &Val::uint(1, 1)).bits(0, 16);
    m.set_next(&starts, &mux(&s.field("command.start"), &inc(&starts.q()), &starts.q()));
    m.set_next(&clears, &mux(&s.field("command.clear"), &inc(&clears.q()), &clears.q()));
    s.drive(&mut m, "pulses.pulses", &slamhdl_hdl::value::concat(&[clears.q(), starts.q()]));
    s.drive(&mut m, "status.done", &event.bit(0));
    s.drive(&mut m, "status.errors", &event.bits(1, 4));
    for f in ["control.enable", "control.threshold", "control.mode", "status.errors"] {
        m.unread(&s.field(f));
    }
    let w = s.window.as_ref().expect("the map has a window");
    // zeros, so that a read before a write is defined on a four-state simulator too
    let ram = m.memory_init("ram", Ty::u(32), &[0; WINDOW_WORDS as usize]);
    m.mem_write(&ram, &(&w.en & &w.we), &w.addr, &w.wdata);
    let rd = m.mem_read(&ram, "ram_rdata", &(&w.en & &!&w.we), &w.addr);
    m.assign(&w.rdata, &rd);
    m.output_val("irq", &s.interrupt);
    m.finish().unwrap_or_else(|e| panic!("{e}"))
}

/// A slave broken in one way, between the slave and the bus.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// The correct slave.
    None,
    /// `BVALID` one clock after an address handshake, data or not (rule 0).
    EarlyResponse,
    /// An `RVALID` pulse in clock 30, read or not (rule 1).
    UnaskedRead,
    /// `BVALID` dropped for a clock while stalled (rule 2).
    DroppedResponse,
    /// `RDATA` changed while stalled (rule 3).
    ChangingData,
    /// `RRESP` `EXOKAY` (rule 4).
    ExclusiveOkay,
    /// `BVALID` high in the first clock after reset (rule 5).
    ValidInReset,
}

impl Fault {
    /// Every fault, with the rule it breaks.
    pub const ALL: [(Fault, u32); 6] = [
        (Fault::EarlyResponse, 0),
        (Fault::UnaskedRead, 1),
        (Fault::DroppedResponse, 2),
        (Fault::ChangingData, 3),
        (Fault::ExclusiveOkay, 4),
        (Fault::ValidInReset, 5),
    ];
}

/// Control inputs and outputs of the bench top.
pub const CONTROL_PORTS: [&str; 5] = ["wr_limit", "rd_limit", "events", "violation", "irq"];

/// The bench top `t_lite_bench_<fault>` (see the [module doc](self)).
pub fn bench_design(fault: Fault) -> TestDesign {
    let dut = dut();
    let mut m = ModuleBuilder::new(&format!("t_lite_bench_{}", format!("{fault:?}").to_lowercase()));
    let wr_limit = m.input("wr_limit", Ty::u(16));
    let rd_limit = m.input("rd_limit", Ty::u(16));
    let event = m.input("events", Ty::u(5));
    let aw = stream_in(&mut m, "aw", &[Field::new("addr", Ty::u(ADDR_BITS))], false, false).into_stream();
    let w = stream_in(&mut m, "w", &[Field::new("data", Ty::u(32)), Field::new("strb", Ty::u(4))], false, false).into_stream();
    let ar = stream_in(&mut m, "ar", &[Field::new("addr", Ty::u(ADDR_BITS))], false, false).into_stream();
    let count = |m: &mut ModuleBuilder, n: &str, fire: &Val| {
        let r = m.reg(n, Ty::u(16), Some(0));
        m.set_next(&r, &mux(fire, &(&r.q() + &Val::uint(1, 1)).bits(0, 16), &r.q()));
        r.q()
    };
    // the gates: at most wr_limit writes (address and data) and rd_limit reads
    let awn = m.wire("aw_n", Ty::u(16));
    let wn = m.wire("w_n", Ty::u(16));
    let arn = m.wire("ar_n", Ty::u(16));
    let aw_en = awn.v().lt(&wr_limit);
    let w_en = wn.v().lt(&wr_limit);
    let ar_en = arn.v().lt(&rd_limit);
    let bready = m.wire("bus_bready", Ty::bit());
    let rready = m.wire("bus_rready", Ty::bit());
    // what the slave sees of READY: a handshake of the bus's (faulted) beats
    let dut_bready = m.wire("dut_bready", Ty::bit());
    let dut_rready = m.wire("dut_rready", Ty::bit());
    let awvalid = &aw.valid & &aw_en;
    let wvalid = &w.valid & &w_en;
    let arvalid = &ar.valid & &ar_en;
    let i = m.instance(
        "dut",
        &dut,
        &[
            ("events", event.clone()),
            ("s_axi_control_awaddr", aw.field("addr").expect("addr").clone()),
            ("s_axi_control_awprot", Val::uint(3, 0)),
            ("s_axi_control_awvalid", awvalid.clone()),
            ("s_axi_control_wdata", w.field("data").expect("data").clone()),
            ("s_axi_control_wstrb", w.field("strb").expect("strb").clone()),
            ("s_axi_control_wvalid", wvalid.clone()),
            ("s_axi_control_bready", dut_bready.v()),
            ("s_axi_control_araddr", ar.field("addr").expect("addr").clone()),
            ("s_axi_control_arprot", Val::uint(3, 0)),
            ("s_axi_control_arvalid", arvalid.clone()),
            ("s_axi_control_rready", dut_rready.v()),
        ],
    );
    let o = |n: &str| i.out(&format!("s_axi_control_{n}"));
    let aw_fire = &awvalid & &o("awready");
    let w_fire = &wvalid & &o("wready");
    let ar_fire = &arvalid & &o("arready");
    let awc = count(&mut m, "aw_count", &aw_fire);
    let wc = count(&mut m, "w_count", &w_fire);
    let arc = count(&mut m, "ar_count", &ar_fire);
    m.assign(&awn, &awc);
    m.assign(&wn, &wc);
    m.assign(&arn, &arc);
    aw.set_ready(&mut m, &(&o("awready") & &aw_en));
    w.set_ready(&mut m, &(&o("wready") & &w_en));
    ar.set_ready(&mut m, &(&o("arready") & &ar_en));

    // the fault, between the slave and the bus
    let cycle = m.reg("cycle", Ty::u(16), Some(0));
    m.set_next(&cycle, &mux(&cycle.q().all_ones(), &cycle.q(), &(&cycle.q() + &Val::uint(1, 1)).bits(0, 16)));
    let first = cycle.q().is_zero();
    let b_stalled = m.reg("b_stalled", Ty::bit(), Some(0));
    let r_stalled = m.reg("r_stalled", Ty::bit(), Some(0));
    let aw_fire_d = m.register("aw_fire_d", &aw_fire, None, Some(0));
    m.unread(&aw_fire_d); // read by one fault only
    let (mut bvalid, bresp, mut rvalid, mut rdata, mut rresp) = (o("bvalid"), o("bresp"), o("rvalid"), o("rdata"), o("rresp"));
    match fault {
        Fault::None => {}
        Fault::EarlyResponse => bvalid = &bvalid | &aw_fire_d,
        Fault::UnaskedRead => rvalid = &rvalid | &cycle.q().equals(&Val::uint(16, 30)),
        Fault::DroppedResponse => bvalid = &bvalid & &!&b_stalled.q(),
        Fault::ChangingData => rdata = mux(&r_stalled.q(), &(&rdata ^ &Val::uint(32, 1)), &rdata),
        Fault::ExclusiveOkay => rresp = &rresp | &Val::uint(2, 1),
        Fault::ValidInReset => bvalid = &bvalid | &first,
    }
    let bvalid = m.name("bus_bvalid", &bvalid);
    let rvalid = m.name("bus_rvalid", &rvalid);
    let b_fire = &bvalid & &bready.v();
    let r_fire = &rvalid & &rready.v();
    m.assign(&dut_bready, &b_fire);
    m.assign(&dut_rready, &r_fire);
    m.set_next(&b_stalled, &(&bvalid & &!&bready.v()));
    m.set_next(&r_stalled, &(&rvalid & &!&rready.v()));

    // the monitor
    let bc = count(&mut m, "b_count", &b_fire);
    let rc = count(&mut m, "r_count", &r_fire);
    let lt = |a: &Val, b: &Val| b.lt(a); // a > b
    let writes_open = lt(&awc, &bc) & lt(&wc, &bc);
    let reads_open = lt(&arc, &rc);
    let prev_bresp = m.register("prev_bresp", &bresp, None, Some(0));
    let prev_r = m.register("prev_r", &slamhdl_hdl::value::concat(&[rresp.clone(), rdata.clone()]), None, Some(0));
    let rules = [
        &bvalid & &!&writes_open,
        &rvalid & &!&reads_open,
        &b_stalled.q() & &(&!&bvalid | &bresp.not_equals(&prev_bresp)),
        &r_stalled.q() & &(&!&rvalid | &slamhdl_hdl::value::concat(&[rresp.clone(), rdata.clone()]).not_equals(&prev_r)),
        &(&bvalid & &bresp.equals(&Val::uint(2, 1))) | &(&rvalid & &rresp.equals(&Val::uint(2, 1))),
        &first & &(&bvalid | &rvalid),
    ];
    let now = slamhdl_hdl::value::concat(&rules.iter().rev().cloned().collect::<Vec<_>>());
    let violation = m.reg("violation_q", Ty::u(6), Some(0));
    m.set_next(&violation, &(&violation.q() | &now));
    m.output_val("violation", &violation.q());
    m.output_val("irq", &i.out("irq"));

    // B and R reach the bench through skid buffers: the bus side's READY
    // follows the bench's back-pressure, and only the monitor judges the
    // bus (a broken slave's beats still make legal streams)
    let (b, b_ready) = Stream::new(&mut m, "b", &bvalid, &[("resp", bresp)], None, None);
    m.assign(&bready, &b_ready);
    let b = b.skid(&mut m, "b_skid");
    stream_out(&mut m, "b", &[Field::new("resp", Ty::u(2))], false, false).connect(&mut m, b);
    let (r, r_ready) = Stream::new(&mut m, "r", &rvalid, &[("data", rdata), ("resp", rresp)], None, None);
    m.assign(&rready, &r_ready);
    let r = r.skid(&mut m, "r_skid");
    stream_out(&mut m, "r", &[Field::new("data", Ty::u(32)), Field::new("resp", Ty::u(2))], false, false).connect(&mut m, r);
    TestDesign::from_design(m.finish().unwrap_or_else(|e| panic!("{e}")))
}

/// Its bench description.
pub fn bench_tb(td: &TestDesign) -> TbSpec {
    slamhdl_gen::tb_spec(td.design.top()).with_control(&CONTROL_PORTS).expect("the control ports exist")
}

/// The reference: what the host sees of [`test_map`]'s slave and its DUT.
#[derive(Clone, Debug)]
pub struct LiteModel {
    /// The words of the read-write registers, by offset.
    rw: Vec<(u32, u32)>,
    starts: u16,
    clears: u16,
    status: u32,
    ram: Vec<u32>,
    map: RegMap,
}

impl Default for LiteModel {
    fn default() -> Self {
        Self::new()
    }
}

impl LiteModel {
    /// After reset.
    pub fn new() -> LiteModel {
        let map = test_map();
        let rw = map.registers.iter().filter(|r| r.access == Access::ReadWrite).map(|r| (r.offset, r.reset_value())).collect();
        LiteModel { rw, starts: 0, clears: 0, status: 0, ram: vec![0; WINDOW_WORDS as usize], map }
    }

    fn mask(r: &Register) -> u32 {
        r.fields.iter().fold(0, |m, f| m | f.mask())
    }

    fn strobe_mask(strb: u8) -> u32 {
        (0..4).filter(|b| strb >> b & 1 == 1).fold(0, |m, b| m | 0xff << (8 * b))
    }

    fn in_window(a: u32) -> Option<usize> {
        (WINDOW_OFFSET..WINDOW_OFFSET + 4 * WINDOW_WORDS).contains(&a).then(|| ((a - WINDOW_OFFSET) / 4) as usize)
    }

    /// A write: its `BRESP`.
    pub fn write(&mut self, addr: u32, data: u32, strb: u8) -> u128 {
        let a = addr & !3;
        if let Some(k) = Self::in_window(a) {
            if strb != 0xf {
                return SLVERR;
            }
            self.ram[k] = data;
            return OKAY;
        }
        let Some(r) = self.map.registers.iter().find(|r| r.offset == a).cloned() else { return SLVERR };
        let (mask, sm) = (Self::mask(&r), Self::strobe_mask(strb));
        match r.access {
            Access::ReadWrite => {
                let w = self.rw.iter_mut().find(|(o, _)| *o == a).expect("a read-write register");
                w.1 = (w.1 & !(sm & mask)) | (data & sm & mask);
            }
            Access::ReadOnly => {}
            Access::Pulse => {
                let ones = data & sm & mask;
                if ones & 1 != 0 {
                    self.starts = self.starts.wrapping_add(1);
                }
                if ones >> 9 & 1 != 0 {
                    self.clears = self.clears.wrapping_add(1);
                }
            }
            Access::Sticky => self.status &= !(data & sm & mask),
        }
        OKAY
    }

    fn rw_value(&self, a: u32) -> u32 {
        self.rw.iter().find(|(o, _)| *o == a).map_or(0, |w| w.1)
    }

    /// A read: `(RDATA, RRESP)`.
    pub fn read(&self, addr: u32) -> (u32, u128) {
        let a = addr & !3;
        if let Some(k) = Self::in_window(a) {
            return (self.ram[k], OKAY);
        }
        let Some(r) = self.map.registers.iter().find(|r| r.offset == a) else { return (0, SLVERR) };
        let v = match r.name.as_str() {
            "id" => ID,
            "echo" => self.rw_value(0x08).wrapping_add(1),
            "pulses" => u32::from(self.clears) << 16 | u32::from(self.starts),
            "status" => self.status,
            "command" => 0,
            _ => self.rw_value(a),
        };
        (v, OKAY)
    }

    /// Events (the DUT's `event` input for a clock): done in bit 0, errors
    /// in bits 1 to 4.
    pub fn event(&mut self, e: u32) {
        self.status |= (e & 1) | (e >> 1 & 0xf) << 4;
    }

    /// The `interrupt` output (`status.done`).
    pub fn interrupt(&self) -> bool {
        self.status & 1 == 1
    }
}

/// One phase: writes, then reads, then an event.
#[derive(Clone, Debug)]
pub struct Phase {
    /// `(addr, data, strb)`.
    pub writes: Vec<(u32, u32, u8)>,
    /// Addresses.
    pub reads: Vec<u32>,
    /// The `event` input pulsed after the reads (0: none).
    pub event: u32,
}

/// Random phases from `seed`: addresses of every register, of the window,
/// unmapped ones and unaligned ones; random data and strobes (mostly all
/// four); the phases' events set and clear the sticky bits.
pub fn random_phases(seed: u64, phases: usize, per_phase: usize) -> Vec<Phase> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    let map = test_map();
    let addr = |next: &mut dyn FnMut() -> u64| -> u32 {
        let x = next();
        match x % 8 {
            // a register; when x % 8 == 3 at an unaligned address (the low bits are ignored)
            0..=3 => map.registers[(x >> 8) as usize % map.registers.len()].offset | ((x >> 40) as u32 % 4 * u32::from(x % 8 == 3)),
            4 | 5 => WINDOW_OFFSET + 4 * ((x >> 8) as u32 % WINDOW_WORDS),
            6 => 0x1c + 4 * ((x >> 8) as u32 % 0x79), // between the registers and the window
            _ => 0x300 + 4 * ((x >> 8) as u32 % 64), // above the window
        }
    };
    (0..phases)
        .map(|_| {
            let writes = (0..per_phase)
                .map(|_| {
                    let a = addr(&mut next);
                    let x = next();
                    let strb = if x % 4 == 0 { (x >> 8) as u8 & 0xf } else { 0xf };
                    (a, (x >> 32) as u32, strb)
                })
                .collect();
            let reads = (0..per_phase).map(|_| addr(&mut next)).collect();
            let event = (next() % 32) as u32;
            Phase { writes, reads, event }
        })
        .collect()
}

/// The vectors of `phases`: the channels' beats, the expected B and R
/// beats from [`LiteModel`], and the script, which lets each phase's
/// writes through, then its reads, pulses its event and checks the
/// interrupt; with `check_violation`, `violation` is expected 0 at the end.
pub fn vectors(phases: &[Phase], check_violation: bool) -> StreamVectors {
    let mut model = LiteModel::new();
    let (mut aw, mut w, mut ar, mut b, mut r) = (vec![], vec![], vec![], vec![], vec![]);
    let mut s = vec![];
    let (mut nw, mut nr) = (0u128, 0u128);
    for p in phases {
        for &(a, d, st) in &p.writes {
            aw.push(Beat::new(u128::from(a)));
            w.push(Beat::new(u128::from(d) | u128::from(st) << 32));
            b.push(Beat::new(model.write(a, d, st)));
        }
        nw += p.writes.len() as u128;
        s.push(Step::set("wr_limit", nw));
        s.push(Step::out_beats("m_axis_b", nw as u64));
        for &a in &p.reads {
            ar.push(Beat::new(u128::from(a)));
            let (d, resp) = model.read(a);
            r.push(Beat::new(u128::from(d) | resp << 32));
        }
        nr += p.reads.len() as u128;
        s.push(Step::set("rd_limit", nr));
        s.push(Step::out_beats("m_axis_r", nr as u64));
        if p.event != 0 {
            s.push(Step::wait(2));
            s.push(Step::set("events", u128::from(p.event)));
            s.push(Step::wait(1));
            s.push(Step::set("events", 0));
            model.event(p.event);
        }
        s.push(Step::wait(3));
        s.push(Step::expect("irq", u128::from(model.interrupt())));
    }
    if check_violation {
        s.push(Step::expect("violation", 0));
    } else {
        s.push(Step::sample("violation"));
    }
    StreamVectors { inputs: vec![aw, w, ar], expected: vec![b, r], status: vec![], control: ControlScript { steps: s }, memory: None }
}
