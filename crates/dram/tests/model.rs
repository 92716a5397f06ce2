//! The timing rules (T1 to T8 in `model.rs`) on hand-computed cases.

mod common;

use common::{ar, aw, drive, w};
use slamhdl_dram::{Dram, DramOptions, MasterOut, MemImage};

fn dram(opts: DramOptions) -> Dram {
    Dram::new(opts, MemImage::zeroed(0, 1 << 16)).unwrap()
}

/// Each port issues one 16-beat read at cycle 0 and takes every R beat;
/// returns the cycles of each port's R beats.
fn two_reads(opts: DramOptions, addr: [u64; 2]) -> (Vec<Vec<u64>>, Dram) {
    let mut d = dram(DramOptions { ports: 2, ..opts });
    let mut beats = vec![Vec::new(), Vec::new()];
    drive(&mut d, 80, |c, p, s| {
        let mut m = MasterOut {
            rready: 1,
            ..Default::default()
        };
        if c == 0 {
            ar(&mut m, addr[p], 16);
        }
        if s.rvalid == 1 {
            beats[p].push(c);
        }
        m
    })
    .unwrap();
    (beats, d)
}

/// T3, T4, T6 with `read_latency = 2`: both ARs handshake in cycle 0 and
/// join the queue in cycle 0, port 0 first (T3). A 16-beat read of 8-byte
/// beats is 128 bytes: 4 blocks of 32 bytes. Port 0's blocks are served in
/// cycles 1, 2, 3, 4 and port 1's in 5, 6, 7, 8 (T4, one slot per cycle,
/// served from the cycle after joining). Port 0's first beat: max(0 + 2,
/// 4 + 1) = 5, its beats 5..=20; port 1's: max(0 + 2, 8 + 1) = 9, beats
/// 9..=24 (T6). 8 slots used in 80 cycles.
#[test]
fn t4_two_ports_16_beat_reads_share_the_slots() {
    let opts = DramOptions {
        read_latency: 2,
        ..Default::default()
    };
    let (beats, d) = two_reads(opts, [0x0, 0x1000]);
    assert_eq!(beats[0], (5..=20).collect::<Vec<_>>());
    assert_eq!(beats[1], (9..=24).collect::<Vec<_>>());
    let c = d.counters();
    assert_eq!(c.slots_used, 8);
    assert_eq!(c.slots_idle, 80 - 8);
    assert_eq!(c.ports[0].read_slots, 4);
    assert_eq!(c.ports[1].read_slots, 4);
    assert_eq!(c.ports[0].read_beats, 16);
    assert_eq!(c.ports[0].read_bytes, 128);
    assert_eq!(c.ports[1].read_latency_max, 9);
    // idle: port 0 has handshakes in cycle 0 (AR) and 5..=20 (R): 80 - 17.
    assert_eq!(c.ports[0].idle_cycles, 80 - 17);
    assert_eq!(c.max_queue, 2);
}

/// The defaults (read latency 40): the slots are done by cycle 8, so both
/// first beats come at max(0 + 40, 5) = 40 and max(0 + 40, 9) = 40: beats
/// 40..=55 on both ports.
#[test]
fn t6_default_latency_hides_the_slots() {
    let (beats, d) = two_reads(DramOptions::default(), [0x0, 0x1000]);
    assert_eq!(beats[0], (40..=55).collect::<Vec<_>>());
    assert_eq!(beats[1], (40..=55).collect::<Vec<_>>());
    assert_eq!(d.counters().ports[0].read_latency_sum, 40);
}

/// T4: a burst needs one slot per distinct block it touches: 16 beats from
/// 0x10 cover 0x10..0x90, blocks 0x00, 0x20, 0x40, 0x60, 0x80: 5 slots
/// (cycles 1..=5), so port 0's first beat is max(2, 6) = 6 and port 1's
/// blocks (from 0x1008: 0x1000..0x1088, 5 blocks) take cycles 6..=10: first
/// beat 11.
#[test]
fn t4_unaligned_bursts_take_a_slot_per_touched_block() {
    let opts = DramOptions {
        read_latency: 2,
        ..Default::default()
    };
    let (beats, d) = two_reads(opts, [0x10, 0x1008]);
    assert_eq!(beats[0][0], 6);
    assert_eq!(beats[1][0], 11);
    assert_eq!(d.counters().slots_used, 10);
}

/// T5 and T3: a write and a read of the same 8 bytes, handshaken in the
/// same cycle (0); the write joins in cycle 0 too (AW and its one W beat).
/// Served in queue order: by port index, and reads before writes on one
/// port. Returns the data the read sees.
fn same_cycle(write_port: usize, read_port: usize) -> u64 {
    let ports = 1 + write_port.max(read_port);
    let mut img = MemImage::zeroed(0, 1 << 16);
    img.bytes[0x40..0x48].copy_from_slice(&0x1111u64.to_le_bytes());
    let mut d = Dram::new(
        DramOptions {
            ports,
            ..Default::default()
        },
        img,
    )
    .unwrap();
    let mut got = None;
    drive(&mut d, 60, |c, p, s| {
        let mut m = MasterOut {
            rready: 1,
            bready: 1,
            ..Default::default()
        };
        if c == 0 && p == write_port {
            aw(&mut m, 0x40, 1);
            w(&mut m, 0x2222, true);
        }
        if c == 0 && p == read_port {
            ar(&mut m, 0x40, 1);
        }
        if s.rvalid == 1 {
            got = Some(s.rdata[0]);
        }
        m
    })
    .unwrap();
    assert_eq!(d.image().bytes[0x40..0x48], 0x2222u64.to_le_bytes());
    got.unwrap()
}

#[test]
fn t5_read_after_write_ordering() {
    // Write on port 0, read on port 1: the write is served first.
    assert_eq!(same_cycle(0, 1), 0x2222);
    // Write on port 1, read on port 0: the read first, it sees the old data.
    assert_eq!(same_cycle(1, 0), 0x1111);
    // One port: the read before the write.
    assert_eq!(same_cycle(0, 0), 0x1111);
}

/// T5: a read handshaken after the write's B sees the write, and a read
/// handshaken the cycle after the write joined (its last W beat) sees it
/// too, even before B.
#[test]
fn t5_read_after_write_on_one_port() {
    let mut d = dram(DramOptions::default());
    let mut got = Vec::new();
    drive(&mut d, 80, |c, _, s| {
        let mut m = MasterOut {
            rready: 1,
            bready: 1,
            ..Default::default()
        };
        if c == 0 {
            aw(&mut m, 0x80, 2);
            w(&mut m, 7, false);
        }
        if c == 1 {
            w(&mut m, 8, true);
        }
        if c == 2 {
            ar(&mut m, 0x88, 1);
        }
        if s.rvalid == 1 {
            got.push((c, s.rdata[0]));
        }
        m
    })
    .unwrap();
    // AR at 2, served at 3 (the write joined at 1, served at 2): 2 + 40.
    assert_eq!(got, vec![(42, 8)]);
}

/// T1: at most 8 reads outstanding per port. Ten single-beat ARs offered
/// back to back with `rready` low until cycle 60: ARs 0..=7 handshake in
/// cycles 0..=7; `arready` is low from cycle 8. The first R beat is taken in
/// cycle 60 (valid from 40), so `arready` is high again in cycle 61: the
/// ninth AR then, the tenth at 62 (R beats 61, 62 free two more).
#[test]
fn t1_outstanding_reads_limit() {
    let mut d = dram(DramOptions::default());
    let mut hs = Vec::new();
    let mut n = 0u64;
    drive(&mut d, 200, |c, _, s| {
        let mut m = MasterOut {
            rready: u8::from(c >= 60),
            ..Default::default()
        };
        if n < 10 {
            ar(&mut m, 0x100 * n, 1);
            if s.arready == 1 {
                hs.push(c);
                n += 1;
            }
        }
        m
    })
    .unwrap();
    assert_eq!(hs, vec![0, 1, 2, 3, 4, 5, 6, 7, 61, 62]);
}

/// T2: at most 8 writes outstanding per port (AW to B). Ten single-beat
/// writes, AW and W together, `bready` low until cycle 50: writes 0..=7 in
/// cycles 0..=7; the first B (valid from 0 + 20) is taken in 50, so the ninth
/// AW handshakes in 51. Its W beat waits with it: W beats ahead of their AW
/// are allowed, so the ninth W beat is taken in cycle 8 and the tenth in 9,
/// both ahead of their AWs (51, 52).
#[test]
fn t2_outstanding_writes_limit_and_w_ahead_of_aw() {
    let mut d = dram(DramOptions::default());
    let (mut awc, mut wc) = (Vec::new(), Vec::new());
    let (mut na, mut nw) = (0u64, 0u64);
    drive(&mut d, 200, |c, _, s| {
        let mut m = MasterOut {
            bready: u8::from(c >= 50),
            ..Default::default()
        };
        if na < 10 {
            aw(&mut m, 0x100 * na, 1);
            if s.awready == 1 {
                awc.push(c);
                na += 1;
            }
        }
        if nw < 10 {
            w(&mut m, nw, true);
            if s.wready == 1 {
                wc.push(c);
                nw += 1;
            }
        }
        m
    })
    .unwrap();
    assert_eq!(awc, vec![0, 1, 2, 3, 4, 5, 6, 7, 51, 52]);
    assert_eq!(wc, (0..10).collect::<Vec<_>>());
    assert!(d.quiescent());
    assert_eq!(d.image().bytes[0x900], 9);
}

/// T2: at most `max_outstanding_writes` W bursts ahead of their AW: with
/// no AW at all, 8 single-beat W bursts are taken (cycles 0..=7), then
/// `wready` stays low.
#[test]
fn t2_w_bursts_ahead_of_aw_are_bounded() {
    let mut d = dram(DramOptions::default());
    let mut wc = Vec::new();
    drive(&mut d, 30, |c, _, s| {
        let mut m = MasterOut::default();
        w(&mut m, wc.len() as u64, true);
        if s.wready == 1 {
            wc.push(c);
        }
        m
    })
    .unwrap();
    assert_eq!(wc, (0..8).collect::<Vec<_>>());
}

/// T7: B comes at max(last W beat + 20, the cycle after the last block):
/// a 16-beat write (4 blocks), AW at 0 and W beats 0..=15: joins at 15,
/// served 16..=19, B valid from max(15 + 20, 20) = 35. With
/// `write_latency = 0`: max(15, 20) = 20.
#[test]
fn t7_b_timing() {
    for (lat, want) in [(20, 35), (0, 20)] {
        let mut d = dram(DramOptions {
            write_latency: lat,
            ..Default::default()
        });
        let mut b = Vec::new();
        drive(&mut d, 60, |c, _, s| {
            let mut m = MasterOut {
                bready: 1,
                ..Default::default()
            };
            if c == 0 {
                aw(&mut m, 0x200, 16);
            }
            if c < 16 {
                w(&mut m, c, c == 15);
            }
            if s.bvalid == 1 {
                b.push(c);
            }
            m
        })
        .unwrap();
        assert_eq!(b, vec![want], "write_latency {lat}");
        assert_eq!(d.counters().ports[0].write_slots, 4);
    }
}

/// Per port and cycle: (cycle, port, arready, awready, wready, rvalid).
type Trace = Vec<(u64, usize, u8, u8, u8, u8)>;

/// A traffic trace under random stalls and extra latency.
fn random_trace(seed: u64) -> (Trace, slamhdl_dram::Counters) {
    let opts = DramOptions {
        ports: 2,
        seed,
        ar_stall_prob: 0.3,
        aw_stall_prob: 0.3,
        w_stall_prob: 0.3,
        read_extra_prob: 0.5,
        read_extra_max: 10,
        write_extra_prob: 0.5,
        write_extra_max: 10,
        ..Default::default()
    };
    let mut d = dram(opts);
    let mut trace = Vec::new();
    // Per port: ARs, AWs and W beats (single-beat bursts), each channel
    // always valid, its payload moving on after each handshake.
    let mut state = [(0u64, 0u64, 0u64); 2];
    drive(&mut d, 400, |c, p, s| {
        let (na, naw, nw) = &mut state[p];
        let mut m = MasterOut {
            rready: 1,
            bready: 1,
            ..Default::default()
        };
        ar(&mut m, 0x400 * p as u64 + 0x20 * (*na % 16), 2);
        aw(&mut m, 0x8000 + 0x400 * p as u64 + 8 * (*naw % 64), 1);
        w(&mut m, *nw, true);
        *na += u64::from(s.arready);
        *naw += u64::from(s.awready);
        *nw += u64::from(s.wready);
        trace.push((c, p, s.arready, s.awready, s.wready, s.rvalid));
        m
    })
    .unwrap();
    (trace, d.counters())
}

/// T8: the same seed gives the same cycles; another seed, other cycles.
#[test]
fn t8_random_stalls_and_latency_are_deterministic_per_seed() {
    let (a, ca) = random_trace(5);
    let (b, cb) = random_trace(5);
    assert_eq!(a, b);
    assert_eq!(ca, cb);
    let (c, _) = random_trace(6);
    assert_ne!(a, c);
    // The stalls do happen, at about the set rate.
    let low = a.iter().filter(|t| t.2 == 0).count();
    assert!(low > 50, "arready low in {low} of {} port-cycles", a.len());
}
