//! One test per protocol rule (R1 to R9 in `check.rs`; R10, four-state
//! values, is the VPI tasks' and is tested in `engines.rs`): a master that
//! breaks exactly that rule, and the violation's cycle, port, channel and
//! rule.

mod common;

use common::{ar, aw, drive, w};
use slamhdl_dram::{Channel, Dram, DramOptions, MasterOut, MemImage, Rule, SlaveOut, Violation};

fn run(opts: DramOptions, f: impl FnMut(u64, usize, &SlaveOut) -> MasterOut) -> (Violation, Dram) {
    let mut d = Dram::new(opts, MemImage::zeroed(0, 1 << 16)).unwrap();
    let v = drive(&mut d, 100, f).expect_err("a violation");
    (v, d)
}

fn check(v: &Violation, cycle: u64, port: usize, channel: Channel, rule: Rule) {
    assert_eq!(
        (v.cycle, v.port, v.channel, v.rule),
        (cycle, port, channel, rule),
        "{v}"
    );
    let s = v.to_string();
    for part in [
        format!("cycle {cycle}"),
        format!("port {port}"),
        format!("channel {channel}"),
        format!("R{} {}", rule.number(), rule.name()),
    ] {
        assert!(s.contains(&part), "`{s}` names `{part}`");
    }
}

fn one_read() -> DramOptions {
    DramOptions {
        max_outstanding_reads: 1,
        ..Default::default()
    }
}

/// R1: with one read outstanding (AR at 0), `arready` is low from cycle 1;
/// the master raises `arvalid` in 1 and drops it in 2.
#[test]
fn r1_valid_held_ar() {
    let (v, mut d) = run(one_read(), |c, _, _| {
        let mut m = MasterOut::default();
        if c <= 1 {
            ar(&mut m, 0x100 * c, 1);
        }
        m
    });
    check(&v, 2, 0, Channel::Ar, Rule::ValidHeld);
    // The model stays failed.
    assert_eq!(d.clock(&[MasterOut::default()]), Err(v));
}

/// R1 on W, port 1: `low` is the first cycle in which port 1's `wready` is
/// low (`w_stall_prob` 0.5, seed 3, found with a probe model: the stall
/// draws do not depend on the traffic); the master offers a W beat in `low`
/// and withdraws it in `low + 1`.
#[test]
fn r1_valid_held_w_on_port_1() {
    let opts = DramOptions {
        ports: 2,
        w_stall_prob: 0.5,
        seed: 3,
        ..Default::default()
    };
    let mut probe = Dram::new(opts.clone(), MemImage::zeroed(0, 1 << 16)).unwrap();
    let mut low = None;
    for c in 0..50 {
        if probe.outputs(1).wready == 0 {
            low = Some(c);
            break;
        }
        probe.clock(&[MasterOut::default(); 2]).unwrap();
    }
    let low = low.expect("a stalled cycle");
    let (v, _) = run(opts, |c, p, _| {
        let mut m = MasterOut::default();
        if p == 1 && c == low {
            w(&mut m, 1, true);
        }
        m
    });
    check(&v, low + 1, 1, Channel::W, Rule::ValidHeld);
}

/// R2: the AR address changes in cycle 2 while `arready` is low (cycle 1's
/// AR waits behind the outstanding one).
#[test]
fn r2_payload_stable_ar() {
    let (v, _) = run(one_read(), |c, _, _| {
        let mut m = MasterOut::default();
        if c <= 2 {
            ar(&mut m, 0x100 * c, 1);
        }
        m
    });
    check(&v, 2, 0, Channel::Ar, Rule::PayloadStable);
}

/// R2 on AW: with one write outstanding, `awlen` changes while waiting.
#[test]
fn r2_payload_stable_aw() {
    let opts = DramOptions {
        max_outstanding_writes: 1,
        ..Default::default()
    };
    let (v, _) = run(opts, |c, _, _| {
        let mut m = MasterOut::default();
        match c {
            0 => {
                aw(&mut m, 0, 1);
                w(&mut m, 0, true);
            }
            1 => aw(&mut m, 0x40, 1),
            2 => aw(&mut m, 0x40, 2),
            _ => {}
        }
        m
    });
    check(&v, 2, 0, Channel::Aw, Rule::PayloadStable);
}

/// R3: `arsize` = 2 (4 bytes) on a 64-bit port, at cycle 3.
#[test]
fn r3_size() {
    let (v, _) = run(DramOptions::default(), |c, _, _| {
        let mut m = MasterOut::default();
        if c == 3 {
            ar(&mut m, 0x40, 1);
            m.arsize = 2;
        }
        m
    });
    check(&v, 3, 0, Channel::Ar, Rule::Size);
}

/// R4: `awburst` = WRAP (2), at cycle 0.
#[test]
fn r4_burst_type() {
    let (v, _) = run(DramOptions::default(), |c, _, _| {
        let mut m = MasterOut::default();
        if c == 0 {
            aw(&mut m, 0x40, 4);
            m.awburst = 2;
        }
        m
    });
    check(&v, 0, 0, Channel::Aw, Rule::BurstType);
}

/// R5: a 17-beat read (`arlen` = 16) against `max_burst` = 16, cycle 1.
#[test]
fn r5_burst_length() {
    let (v, _) = run(DramOptions::default(), |c, _, _| {
        let mut m = MasterOut::default();
        if c == 1 {
            ar(&mut m, 0, 17);
        }
        m
    });
    check(&v, 1, 0, Channel::Ar, Rule::BurstLength);
}

/// R6: `araddr` = 0x44 is not a multiple of 8, cycle 0, port 2 of 3.
#[test]
fn r6_aligned() {
    let (v, _) = run(
        DramOptions {
            ports: 3,
            ..Default::default()
        },
        |c, p, _| {
            let mut m = MasterOut::default();
            if c == 0 {
                ar(&mut m, if p == 2 { 0x44 } else { 0x40 }, 1);
            }
            m
        },
    );
    check(&v, 0, 2, Channel::Ar, Rule::Aligned);
}

/// R7: 16 beats of 8 bytes from 0xfc0 end at 0x1040, past the 4 KB
/// boundary at 0x1000; 8 beats from 0xfc0 end exactly at it (legal).
#[test]
fn r7_4k_boundary() {
    let (v, _) = run(DramOptions::default(), |c, _, _| {
        let mut m = MasterOut {
            rready: 1,
            ..Default::default()
        };
        match c {
            0 => ar(&mut m, 0xfc0, 8),
            1 => ar(&mut m, 0xfc0, 16),
            _ => {}
        }
        m
    });
    check(&v, 1, 0, Channel::Ar, Rule::Boundary4k);
}

/// R8: the memory is 0..0x10000; a write at 0x10000 (cycle 2) is outside,
/// one ending at 0x10000 (cycle 0) inside.
#[test]
fn r8_in_memory() {
    let (v, _) = run(DramOptions::default(), |c, _, _| {
        let mut m = MasterOut {
            bready: 1,
            ..Default::default()
        };
        match c {
            0 => {
                aw(&mut m, 0xfff8, 1);
                w(&mut m, 1, true);
            }
            2 => aw(&mut m, 0x10000, 1),
            _ => {}
        }
        m
    });
    check(&v, 2, 0, Channel::Aw, Rule::InMemory);
}

/// R8 with a memory not at 0: an image at 0x8000_0000; a read at 0x40 is
/// below it.
#[test]
fn r8_in_memory_below_base() {
    let mut d = Dram::new(DramOptions::default(), MemImage::zeroed(0x8000_0000, 4096)).unwrap();
    let v = drive(&mut d, 10, |c, _, _| {
        let mut m = MasterOut::default();
        if c == 4 {
            ar(&mut m, 0x40, 1);
        }
        m
    })
    .unwrap_err();
    check(&v, 4, 0, Channel::Ar, Rule::InMemory);
}

/// R9: a 4-beat AW (cycle 0) whose W beats carry WLAST on beat 2 (cycle 1).
#[test]
fn r9_wlast_early() {
    let (v, _) = run(DramOptions::default(), |c, _, _| {
        let mut m = MasterOut::default();
        if c == 0 {
            aw(&mut m, 0x80, 4);
        }
        if c < 4 {
            w(&mut m, c, c == 1);
        }
        m
    });
    check(&v, 1, 0, Channel::W, Rule::WLast);
}

/// R9: no WLAST on beat 4 of a 4-beat burst (cycle 3).
#[test]
fn r9_wlast_missing() {
    let (v, _) = run(DramOptions::default(), |c, _, _| {
        let mut m = MasterOut::default();
        if c == 0 {
            aw(&mut m, 0x80, 4);
        }
        if c < 5 {
            w(&mut m, c, c == 4);
        }
        m
    });
    check(&v, 3, 0, Channel::W, Rule::WLast);
}

/// R9 for W ahead of AW: two W beats, WLAST on the second (cycles 0, 1),
/// then an AW of 4 beats at cycle 5: found at the AW.
#[test]
fn r9_wlast_ahead_of_aw() {
    let (v, _) = run(DramOptions::default(), |c, _, _| {
        let mut m = MasterOut::default();
        if c < 2 {
            w(&mut m, c, c == 1);
        }
        if c == 5 {
            aw(&mut m, 0x80, 4);
        }
        m
    });
    check(&v, 5, 0, Channel::W, Rule::WLast);
    assert!(v.detail.contains("cycle 1"), "{v}");
}

/// R9 for W ahead of AW without WLAST: 16 beats (max_burst) without WLAST,
/// the 16th at cycle 15.
#[test]
fn r9_wlast_never_ahead_of_aw() {
    let (v, _) = run(DramOptions::default(), |c, _, _| {
        let mut m = MasterOut::default();
        w(&mut m, c, false);
        m
    });
    check(&v, 15, 0, Channel::W, Rule::WLast);
}

/// The legal versions of the same traffic raise nothing (no false alarm),
/// and every rule has a name and a number.
#[test]
fn legal_traffic_and_rule_names() {
    let mut d = Dram::new(DramOptions::default(), MemImage::zeroed(0, 1 << 16)).unwrap();
    drive(&mut d, 100, |c, _, s| {
        let mut m = MasterOut {
            rready: 1,
            bready: 1,
            ..Default::default()
        };
        if c == 0 {
            ar(&mut m, 0xfc0, 8);
            aw(&mut m, 0xfff8, 1);
            w(&mut m, 1, true);
        }
        let _ = s;
        m
    })
    .unwrap();
    assert!(d.quiescent());
    for (i, r) in Rule::ALL.iter().enumerate() {
        assert_eq!(r.number() as usize, i + 1);
        assert_eq!(Rule::from_name(r.name()), Some(*r));
    }
}
