//! The conditional builder (`when` / `elsewhen` / `otherwise`, `switch`),
//! state machines and counters: the DSL simulator agrees with plain-Rust
//! models written independently here (if/else, `match`, transition tables)
//! on thousands of random cycles, and Verilator and Icarus agree with the
//! simulator on the same vectors.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slamhdl_verify::dsl::{counter_design, fsm_design, three_engines, when_design, CTL_STATES, TOG_STATES};
use std::collections::BTreeMap;

const CYCLES: usize = 5000;

/// Random rows: each input is 1 with probability `p` (one-bit inputs named
/// in `probs`) or uniform over its width.
fn rows(inputs: &[(String, u32)], probs: &[(&str, f64)], seed: u64) -> Vec<BTreeMap<String, u128>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..CYCLES)
        .map(|_| {
            inputs
                .iter()
                .map(|(n, w)| {
                    let v = match probs.iter().find(|(k, _)| k == n) {
                        Some((_, p)) => rng.gen_bool(*p) as u128,
                        None => rng.gen::<u128>() & ((1u128 << w) - 1),
                    };
                    (n.clone(), v)
                })
                .collect()
        })
        .collect()
}

fn outputs(pairs: &[(&str, u128)]) -> BTreeMap<String, u128> {
    pairs.iter().map(|(k, v)| (k.to_string(), *v)).collect()
}

#[test]
fn when_and_switch_agree_with_if_else_and_match_on_three_engines() {
    let td = when_design();
    let stimulus = rows(&td.inputs, &[("c1", 0.5), ("c2", 0.5), ("en", 0.6)], 3);
    // register state after reset
    let (mut acc, mut r2, mut r3) = (0u128, 3u128, 1u128);
    let compared = three_engines(&td, &stimulus, |r| {
        let (c1, c2, en) = (r["c1"] == 1, r["c2"] == 1, r["en"] == 1);
        let (sel, sel3, d, e) = (r["sel"], r["sel3"], r["d"], r["e"]);
        let mut y = 0x5a;
        if c1 {
            y = d;
            if c2 {
                y = e;
            }
        } else if c2 {
            y = d ^ e;
        }
        if sel == 3 {
            y = 0xff;
        }
        let z = match sel3 {
            0 => d,
            1 => e,
            5 => d & e,
            _ => 0x11,
        };
        let z2 = match sel {
            0 => e,
            1 => d & 0xf,
            2 => 7,
            _ => d | e,
        };
        let o = outputs(&[("y_o", y), ("z_o", z), ("z2", z2), ("acc_q", acc), ("r2_q", r2), ("r3_q", r3)]);
        if c1 {
            acc = d;
        } else if c2 {
            acc = (acc + e) & 0xff;
        }
        r2 = if c2 { e } else { d };
        if en {
            r3 = if c1 { d } else { e };
        }
        o
    });
    assert_eq!(compared, CYCLES as u64 * 6);
}

#[test]
fn state_machines_follow_their_transition_tables_on_three_engines() {
    let td = fsm_design();
    let stimulus = rows(&td.inputs, &[("go", 0.4), ("stop", 0.2), ("c1", 0.3), ("c2", 0.3)], 5);
    let idx = |names: &[&str], s: &str| names.iter().position(|x| *x == s).unwrap() as u128;
    let ctl = |s: &str| idx(&CTL_STATES, s);
    let tog = |s: &str| idx(&TOG_STATES, s);
    let (mut c, mut t) = (ctl("IDLE"), tog("C"));
    let mut seen_ctl = [false; 5];
    let mut seen_tog = [false; 4];
    let compared = three_engines(&td, &stimulus, |r| {
        let (go, stop, c1, c2) = (r["go"] == 1, r["stop"] == 1, r["c1"] == 1, r["c2"] == 1);
        seen_ctl[c as usize] = true;
        seen_tog[t as usize] = true;
        let busy = (c == ctl("RUN") || c == ctl("WAIT")) as u128;
        let o = outputs(&[("ctl", c), ("busy", busy), ("tog", t), ("in_b", (t == tog("B")) as u128)]);
        c = match CTL_STATES[c as usize] {
            "IDLE" if go => ctl("LOAD"),
            "LOAD" => ctl("RUN"),
            "RUN" if stop => ctl("DONE"),
            "RUN" if c1 => ctl("WAIT"),
            "WAIT" if c2 => ctl("RUN"),
            "WAIT" if stop => ctl("DONE"),
            "DONE" if !go => ctl("IDLE"),
            _ => c,
        };
        t = match TOG_STATES[t as usize] {
            "A" if c1 => tog("B"),
            "B" if c2 => tog("C"),
            "B" if c1 => tog("A"),
            "C" => tog("D"),
            "D" if go => tog("A"),
            _ => t,
        };
        o
    });
    assert_eq!(compared, CYCLES as u64 * 4);
    assert!(seen_ctl.iter().all(|&s| s) && seen_tog.iter().all(|&s| s), "every state visited: {seen_ctl:?} {seen_tog:?}");
}

#[test]
fn counters_count_wrap_clear_and_load_on_three_engines() {
    let td = counter_design();
    let stimulus = rows(&td.inputs, &[("en", 0.7), ("clr", 0.04), ("ld", 0.08)], 9);
    let (mut a, mut b, mut c) = (0u128, 0u128, 0u128);
    let (mut wraps_a, mut loads_above_max) = (0, 0);
    let compared = three_engines(&td, &stimulus, |r| {
        let (en, clr, ld, lv) = (r["en"] == 1, r["clr"] == 1, r["ld"] == 1, r["lv"]);
        let (amax, bmax, cmax) = (a >= 9, b >= 15, c >= 5);
        let awrap = en && amax && !clr && !ld;
        let o = outputs(&[
            ("cnt_a_q", a),
            ("cnt_a_max", amax as u128),
            ("cnt_a_wrap_o", awrap as u128),
            ("cnt_b_q", b),
            ("cnt_b_max", bmax as u128),
            ("cnt_b_wrap_o", bmax as u128),
            ("cnt_c_q", c),
            ("cnt_c_max", cmax as u128),
            ("cnt_c_wrap_o", (cmax && !clr) as u128),
        ]);
        wraps_a += awrap as u32;
        a = if clr {
            0
        } else if ld {
            loads_above_max += (lv > 9) as u32;
            lv
        } else if en {
            if amax { 0 } else { a + 1 }
        } else {
            a
        };
        b = if bmax { 0 } else { b + 1 };
        c = if clr || cmax { 0 } else { c + 1 };
        o
    });
    assert_eq!(compared, CYCLES as u64 * 9);
    assert!(wraps_a > 50 && loads_above_max > 20, "{wraps_a} wraps, {loads_above_max} loads above max");
}
