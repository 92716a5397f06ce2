//! The normalisation function unit's divider (Eventor, "Canonical
//! Projection Module": PE_Z0's "Normalization Function Unit"): the 17-stage
//! restoring divider of `docs/eventor-quantization.md` [PE_Z0 4], fully
//! pipelined, one division per clock.
//!
//! # What it computes
//!
//! Operands, as [PE_Z0 4] types them:
//!
//! * `num`: `n = |p| * 2^7`, unsigned, [`NUM_BITS`] = 56 bits (the
//!   magnitude of the 50-bit `sQ22.28` sum `p_0` or `p_1`, shifted by the 7
//!   fraction bits of the result);
//! * `den`: `d = w' > 0`, the 50-bit signed `w'` known positive, so its
//!   [`DEN_BITS`] = 49 magnitude bits, unsigned;
//! * `neg`: the sign of `p` (1 when `p < 0`).
//!
//! Result `q` (`sQ9.7`, 16 bits, raw) `= round_half_away_from_zero(±n / d)`:
//! `|q| = floor((2n + d) / (2d))` with the sign given by `neg`. As the
//! document prescribes, the divider computes `m = floor(2n / d)`, 16
//! quotient bits plus one rounding bit, one bit per stage (stage `k`
//! decides bit `16 - k`): the partial remainder `r < d` (49 bits) becomes
//! `2r + b` with `b` the next bit of `2n` (the bits `n[15]` down to `n[0]`,
//! then the `0` of the doubling), and when `2r + b >= d` the stage takes
//! `d` off and sets the quotient bit, otherwise it keeps `2r + b` (the
//! restoring form: a 50-bit subtraction whose sign selects). The first
//! remainder is `floor(2n / 2^17) = n >> 16`. Then `|q| = (m + 1) >> 1`
//! (`m` odd rounds up: ties go away from zero), and `q = -|q|` when `neg`.
//!
//! # Precondition (the range rule, [PE_Z0 5])
//!
//! `d >= 1` and `q` in `sQ9.7`: `2n < 65535 d` when `neg = 0` (`|q| <=
//! 32767`), `2n < 65537 d` when `neg = 1` (`|q| <= 32768`). Then `m <=
//! 65536 < 2^17`, so `n >> 16 < d` and 17 quotient bits are exact. PE_Z0
//! tests exactly this before the divider and sends only events that pass
//! (`valid` 0 otherwise); for operands outside it the quotient is not
//! specified (no overflow is detected here: the range test is the
//! overflow rule).
//!
//! # Timing
//!
//! [`LATENCY`] = 18 cycles: one register per quotient stage (17) and one
//! for the rounding increment and the sign. The pipeline advances when
//! `ce` is 1 (one division accepted per enabled clock); a result leaves in
//! a cycle with `ce` and `valid_out` both 1, 18 enabled clocks after its
//! operands entered. When `valid_out` is 0, `q` is 0. Only the valid
//! registers and the output register are reset.

use slamhdl_hdl::blocks::pipe::Pipe;
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::value::concat;
use slamhdl_hdl::{mux, ElabError, ModuleBuilder, Ty, Val};

/// Width of the numerator `n = |p| * 2^7` [PE_Z0 4].
pub const NUM_BITS: u32 = 56;
/// Width of the divisor `d = w'` (positive: the magnitude bits of a 50-bit value) [PE_Z0 4].
pub const DEN_BITS: u32 = 49;
/// Quotient bits of `m = floor(2n / d)`: 16 plus the rounding bit [PE_Z0 4].
pub const QUOTIENT_BITS: u32 = 17;
/// Register stages: one per quotient bit and one for the rounding and sign.
pub const LATENCY: u32 = QUOTIENT_BITS + 1;
/// The result's type: `sQ9.7` raw.
pub const Q_TY: Ty = Ty::sq(9, 7);

/// The divider module `<prefix>_eventor_divider`: inputs `ce`, `valid`,
/// `num` (u56), `den` (u49), `neg` (1 bit); outputs `valid_out` (1 bit) and
/// `q` (`sQ9.7`); latency [`LATENCY`] (see the [module doc](self)).
pub fn build(prefix: &str) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&format!("{prefix}_eventor_divider"));
    m.set_doc(
        "Eventor PE_Z0 normalisation divider (docs/eventor-quantization.md, PE_Z0 4): \
         q = round_half_away(+-num / den) in sQ9.7, 17-stage restoring divider of m = floor(2 num / den), |q| = (m + 1) >> 1.",
    );
    m.set_latency(LATENCY);
    let ce = m.input("ce", Ty::bit());
    let valid = m.input("valid", Ty::bit());
    let num = m.input("num", Ty::u(NUM_BITS));
    let den = m.input("den", Ty::u(DEN_BITS));
    let neg = m.input("neg", Ty::bit());
    let mut p = Pipe::new("div", &ce);
    let den0 = p.at(&den, 0);
    // the first partial remainder: floor(2n / 2^17) = n >> 16 (< d by the precondition)
    let mut r = p.at(&num.bits(16, NUM_BITS - 16).extend(Ty::u(DEN_BITS)), 0);
    // the numerator bits still to bring down: n[15 - k : 0] at stage k
    let mut lo = Some(p.at(&num.bits(0, 16), 0));
    let mut quot: Option<Val> = None;
    let mut v = p.at(&valid, 0);
    for k in 0..QUOTIENT_BITS {
        let d = p.delay_to(&mut m, "den", &den0, k);
        let (bit, rest) = match &lo {
            Some(l) => {
                let w = l.v.width();
                (l.v.bit(w - 1), (w > 1).then(|| l.v.bits(0, w - 1)))
            }
            None => (Val::uint(1, 0), None),
        };
        let r2 = concat(&[r.v.clone(), bit]); // 2r + b: u50
        let diff = &r2 - &d.v; // s51
        let ge = !&diff.bit(DEN_BITS + 1); // 2r + b >= d
        let qb = match &quot {
            Some(q) => concat(&[q.clone(), ge.clone()]),
            None => ge.clone(),
        };
        let qs = p.reg(&mut m, &format!("m{k}"), &p.at(&qb, k));
        quot = Some(qs.v);
        if k + 1 < QUOTIENT_BITS {
            // the remainder stays below d: 49 bits either way
            let rn = mux(&ge, &diff.bits(0, DEN_BITS), &r2.bits(0, DEN_BITS));
            r = p.reg(&mut m, &format!("r{k}"), &p.at(&rn, k));
            lo = rest.map(|x| p.at(&x, k)).map(|x| p.reg(&mut m, &format!("n{k}"), &x));
        }
        v = p.reg_reset(&mut m, &format!("valid{k}"), &v, 0);
    }
    let mq = quot.expect("17 stages");
    let s = QUOTIENT_BITS;
    // |q| = (m + 1) >> 1 <= 65536: 17 bits; the sign; sQ9.7 by the precondition
    let mag = (&mq + &Val::uint(1, 1)).bits(1, QUOTIENT_BITS);
    let negd = p.delay_to(&mut m, "neg", &p.at(&neg, 0), s);
    let signed = mux(&negd.v, &-&mag, &mag.extend(Ty::s(QUOTIENT_BITS + 1)));
    let q = signed.bits(0, 16).as_signed().with_frac(Q_TY.frac);
    let q = mux(&v.v, &q, &Val::constant(Q_TY, 0));
    let q = m.register("div_q", &q, Some(&ce), Some(0));
    let vo = p.reg_reset(&mut m, "valid_out", &v, 0);
    debug_assert_eq!(vo.stage, LATENCY);
    m.output_val("valid_out", &vo.v);
    m.output_val("q", &q);
    m.finish()
}
