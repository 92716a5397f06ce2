//! Masters shared by the tests.
#![allow(dead_code)]

use slamhdl_dram::{Dram, MasterOut, SlaveOut, Violation};

/// One operation of a `ScriptMaster`.
#[derive(Clone, Copy, Debug)]
pub struct Op {
    pub write: bool,
    pub addr: u64,
    /// arlen / awlen (beats - 1).
    pub len: u8,
    /// Writes: cycles from the op's start (W beat 0 valid) to `awvalid`.
    pub aw_delay: u32,
}

/// Beat `i` of op `k` of port `p` (64-bit data).
pub fn wdata(p: usize, k: usize, addr: u64, i: u32) -> u64 {
    ((p as u64) << 60) | ((k as u64) << 52) | (addr + 8 * u64::from(i))
}

/// The strobe of op `k`.
pub fn wstrb(k: usize) -> u16 {
    if k % 3 == 1 {
        0x3c
    } else {
        0xff
    }
}

/// A registered AXI master that runs its ops one after the other: a read
/// raises `arvalid` until AR, then takes every R beat (`rready` is always
/// high) and the next op starts the cycle after `rlast`; a write raises
/// W beat 0 at once and `awvalid` `aw_delay` cycles later, and the next op
/// starts the cycle after B (`bready` always high). `sum` folds every R beat:
/// `sum = rotl(sum, 1) ^ rdata`. The C++ and Verilog copies in
/// `tests/engines.rs` follow this line by line.
pub struct ScriptMaster {
    pub port: usize,
    pub ops: Vec<Op>,
    pub k: usize,
    pub out: MasterOut,
    cnt: u32,
    aw_done: bool,
    beat: u32,
    pub sum: u64,
}

impl ScriptMaster {
    pub fn new(port: usize, ops: Vec<Op>) -> Self {
        let mut m = ScriptMaster {
            port,
            ops,
            k: 0,
            out: MasterOut {
                rready: 1,
                bready: 1,
                ..Default::default()
            },
            cnt: 0,
            aw_done: false,
            beat: 0,
            sum: 0,
        };
        m.start();
        m
    }

    pub fn done(&self) -> bool {
        self.k >= self.ops.len()
    }

    fn start(&mut self) {
        let Some(&op) = self.ops.get(self.k) else {
            return;
        };
        let o = &mut self.out;
        if op.write {
            o.awaddr = op.addr;
            o.awlen = op.len;
            o.awsize = 3;
            o.awburst = 1;
            o.wdata = [wdata(self.port, self.k, op.addr, 0), 0];
            o.wstrb = wstrb(self.k);
            o.wlast = u8::from(op.len == 0);
            o.wvalid = 1;
            self.cnt = op.aw_delay;
            o.awvalid = u8::from(self.cnt == 0);
            self.aw_done = false;
            self.beat = 0;
        } else {
            o.araddr = op.addr;
            o.arlen = op.len;
            o.arsize = 3;
            o.arburst = 1;
            o.arvalid = 1;
        }
    }

    /// The rising edge, with what the slave drove this cycle.
    pub fn tick(&mut self, s: &SlaveOut) {
        let Some(&op) = self.ops.get(self.k) else {
            return;
        };
        let cur = self.out;
        let mut fin = false;
        if op.write {
            if cur.awvalid == 1 && s.awready == 1 {
                self.out.awvalid = 0;
                self.aw_done = true;
            } else if cur.awvalid == 0 && !self.aw_done {
                self.cnt -= 1;
                if self.cnt == 0 {
                    self.out.awvalid = 1;
                }
            }
            if cur.wvalid == 1 && s.wready == 1 {
                if self.beat == u32::from(op.len) {
                    self.out.wvalid = 0;
                } else {
                    self.beat += 1;
                    self.out.wdata = [wdata(self.port, self.k, op.addr, self.beat), 0];
                    self.out.wlast = u8::from(self.beat == u32::from(op.len));
                }
            }
            if s.bvalid == 1 {
                fin = true;
            }
        } else {
            if cur.arvalid == 1 && s.arready == 1 {
                self.out.arvalid = 0;
            }
            if s.rvalid == 1 {
                self.sum = self.sum.rotate_left(1) ^ s.rdata[0];
                if s.rlast == 1 {
                    fin = true;
                }
            }
        }
        if fin {
            self.k += 1;
            self.start();
        }
    }
}

/// Runs script masters (one per port) until all are done; returns the
/// number of cycles.
pub fn run_script(
    dram: &mut Dram,
    masters: &mut [ScriptMaster],
    max: u64,
) -> Result<u64, Violation> {
    while !masters.iter().all(|m| m.done()) {
        assert!(
            dram.cycle() < max,
            "the script did not finish in {max} cycles"
        );
        let s: Vec<SlaveOut> = (0..masters.len()).map(|p| dram.outputs(p)).collect();
        let m: Vec<MasterOut> = masters.iter().map(|m| m.out).collect();
        dram.clock(&m)?;
        for (mm, ss) in masters.iter_mut().zip(&s) {
            mm.tick(ss);
        }
    }
    Ok(dram.cycle())
}

/// Drives the model with a function of (cycle, port, slave outputs) for
/// `cycles` cycles; returns the first violation.
pub fn drive(
    dram: &mut Dram,
    cycles: u64,
    mut f: impl FnMut(u64, usize, &SlaveOut) -> MasterOut,
) -> Result<(), Violation> {
    for _ in 0..cycles {
        let c = dram.cycle();
        let m: Vec<MasterOut> = (0..dram.ports())
            .map(|p| f(c, p, &dram.outputs(p)))
            .collect();
        dram.clock(&m)?;
    }
    Ok(())
}

/// An AR request of `beats` 64-bit beats.
pub fn ar(m: &mut MasterOut, addr: u64, beats: u32) {
    m.araddr = addr;
    m.arlen = (beats - 1) as u8;
    m.arsize = 3;
    m.arburst = 1;
    m.arvalid = 1;
}

/// An AW request of `beats` 64-bit beats.
pub fn aw(m: &mut MasterOut, addr: u64, beats: u32) {
    m.awaddr = addr;
    m.awlen = (beats - 1) as u8;
    m.awsize = 3;
    m.awburst = 1;
    m.awvalid = 1;
}

/// A W beat.
pub fn w(m: &mut MasterOut, data: u64, last: bool) {
    m.wdata = [data, 0];
    m.wstrb = 0xff;
    m.wlast = u8::from(last);
    m.wvalid = 1;
}
