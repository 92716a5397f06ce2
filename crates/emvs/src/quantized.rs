//! The `quantized` engine: Eventor's fixed-point EMVS with nearest voting,
//! exactly as `docs/eventor-quantization.md` defines it (that document is
//! normative; every rule below restates one of its rules, with its section
//! in brackets, so the two can be checked against each other line by line).
//!
//! Notation: `sQm.n` is a two's-complement integer `raw` of `m + n` bits
//! standing for `raw / 2^n` (`m` counts the sign bit). "Round half away
//! from zero" of a real `v` is `sign(v) floor(|v| + 1/2)` (`f64::round`).
//! `>>` on a negative integer rounds toward minus infinity (Rust's `>>` on
//! signed integers is arithmetic).
//!
//! ```text
//! f64 (not bit-exact)         | integer arithmetic (bit-exact contract)
//! rectification table -> sQ9.7 events ─┐
//! H -> 2^k H -> sQ11.21 ───────────────┼─► PE_Z0: canonical() ─► PE_Zi: voxel() ─► vote(): u16, saturating
//! phi -> sQ11.21 or skip ──────────────┘        (X0, Y0) sQ9.7      (x_i, y_i) 8-bit
//!        quantize_lut, quantize_packet          QuantizedPacket: --dump-packets / --load-packets
//! ```
//!
//! The contract starts at [`QuantizedPacket`]: the quantized `H`, `phi` and
//! events. After [`quantize_packet`] there is no floating point: every value
//! is an integer whose width is bounded in the function that computes it,
//! every operation is exact in the Rust type used (`i64`, or `i128` in the
//! division helper), so debug builds (which panic on overflow) and release
//! builds (which would wrap) compute the same, and a debug run of the
//! engine (the `debug_build_gives_the_same_dsi` test) shows no overflow.
//!
//! Counters, one per drop/skip rule of the document, are in [`QuantCounts`]
//! and `stats.json` (`skipped` counts events, `quantized` every counter).

use std::sync::Mutex;

use nalgebra::Matrix3;
use serde::Serialize;
use slamhdl_events::RectLut;

use crate::dsi::{Dsi, DsiShape};
use crate::geometry::PacketGeometry;
use crate::reconstruct::{thread_count, PreparedPacket};

/// Fraction bits of `sQ9.7` (events, canonical coordinates).
pub const EVENT_FRAC: u32 = 7;
/// Fraction bits of `sQ11.21` (`H`, `phi`).
pub const COEF_FRAC: u32 = 21;
/// Fraction bits of the products and sums (`7 + 21`).
pub const PRODUCT_FRAC: u32 = EVENT_FRAC + COEF_FRAC;
/// `H` is scaled by `2^k` so that its largest magnitude is below this.
pub const H_SCALE_BOUND: f64 = 1023.0;
/// The constant `1` of the homogeneous event `(x, y, 1)` as an `sQ9.7` raw value.
pub const ONE_Q9_7: i64 = 1 << EVENT_FRAC;
/// The largest DSI width or height: voxel coordinates are 8-bit.
pub const MAX_DIM_XY: usize = 256;

// ---------------------------------------------------------------------------
// Float to fixed point (the part before the contract).

/// `v * 2^k`, exactly (a power-of-two scaling is exact in `f64` unless the
/// result leaves the normal range; a result below `2^-1022` may lose bits,
/// which never matters here because such a value rounds to raw 0 anyway).
pub fn ldexp(mut v: f64, mut k: i32) -> f64 {
    // 2^j for j in [-1022, 1023], from its bits.
    let pow2 = |j: i32| f64::from_bits(((j + 1023) as u64) << 52);
    while k > 1000 {
        v *= pow2(1000);
        k -= 1000;
    }
    while k < -1000 {
        v *= pow2(-1000);
        k += 1000;
    }
    v * pow2(k)
}

/// `floor(log2 m)` of a positive finite `m`, exactly (from the bits).
fn binary_exponent(m: f64) -> i32 {
    let e = ((m.to_bits() >> 52) & 0x7ff) as i32;
    if e == 0 {
        // subnormal: scale into the normal range first (exact)
        binary_exponent(m * ldexp(1.0, 64)) - 64
    } else {
        e - 1023
    }
}

/// `round_half_away_from_zero(v * 2^frac)` as an integer, `None` when `v`
/// is not finite or the result does not fit 62 bits (far beyond every
/// fixed-point range used here).
pub fn fixed_raw(v: f64, frac: u32) -> Option<i64> {
    if !v.is_finite() {
        return None;
    }
    // exact scaling, then f64::round: half away from zero, exact
    let r = ldexp(v, frac as i32).round();
    (r.abs() <= ldexp(1.0, 62)).then_some(r as i64)
}

/// [Quantizing 1] One rectified coordinate to `sQ9.7`:
/// `raw = round_half_away_from_zero(u * 128)`, `None` when `raw` is outside
/// `[-32768, 32767]` (that is, `u` outside `(-256.00390625, 255.99609375)`)
/// or `u` is not finite.
pub fn quantize_coord(u: f64) -> Option<i16> {
    fixed_raw(u, EVENT_FRAC).and_then(|r| i16::try_from(r).ok())
}

/// [Quantizing 1] The rectification table to `sQ9.7`, entry by entry
/// (`xy[y * width + x]`): `None` for a pixel whose `u` or `v` does not fit;
/// its events are dropped and counted as `rectified_out_of_range`.
pub fn quantize_lut(lut: &RectLut) -> Vec<Option<(i16, i16)>> {
    quantize_rect(&lut.xy)
}

/// [`quantize_lut`] of a bare table of `[u, v]` entries.
pub fn quantize_rect(xy: &[[f64; 2]]) -> Vec<Option<(i16, i16)>> {
    xy.iter().map(|&[u, v]| Some((quantize_coord(u)?, quantize_coord(v)?))).collect()
}

/// [Quantizing 2] The scale exponent of `H`: the largest integer `k` with
/// `M * 2^k < 1023`, `M = max |h_ij|`; `None` when `M = 0` or `M` is not
/// finite (the packet is dropped: `degenerate_packet`).
///
/// With `M = f 2^e`, `f` in `[1, 2)`, `M 2^(9 - e)` is in `[512, 1024)`:
/// `k = 9 - e`, or `8 - e` when that product is `>= 1023`. So the largest
/// scaled entry is in `[511.5, 1023)`.
pub fn h_scale_exp(m: f64) -> Option<i32> {
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    let k = 9 - binary_exponent(m);
    Some(if ldexp(m, k) >= H_SCALE_BOUND { k - 1 } else { k })
}

/// Why a packet is not quantized.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Skip {
    /// [Quantizing 2] `H` is zero or not finite: `degenerate_packet`.
    #[error("H is zero or not finite (degenerate packet)")]
    Degenerate,
}

/// [Quantizing 2] `H` to `sQ11.21` raw values, row-major
/// (`h[3 r + c] = raw(h_rc)`), and the scale exponent `k`:
/// `h'_ij = 2^k h_ij`, `raw = round_half_away_from_zero(h'_ij * 2^21)`.
/// Since `|h'_ij| < 1023`, `|raw| <= 1023 * 2^21 < 2^31`: no entry can
/// overflow.
pub fn quantize_h(h: &Matrix3<f64>) -> Result<([i32; 9], i32), Skip> {
    let mut m = 0.0f64;
    for v in h.iter() {
        if !v.is_finite() {
            return Err(Skip::Degenerate);
        }
        m = m.max(v.abs());
    }
    let k = h_scale_exp(m).ok_or(Skip::Degenerate)?;
    let mut raw = [0i32; 9];
    for r in 0..3 {
        for c in 0..3 {
            // round(2^k h * 2^21) = round(h * 2^(k + 21)), both exact scalings
            let q = fixed_raw(ldexp(h[(r, c)], k), COEF_FRAC);
            raw[3 * r + c] = q.and_then(|q| i32::try_from(q).ok()).ok_or(Skip::Degenerate)?;
        }
    }
    Ok((raw, k))
}

/// [Quantizing 3] One plane's `phi = (phi_a, phi_bx, phi_by)` to
/// `sQ11.21`: `raw = round_half_away_from_zero(phi * 2^21)` each; `None`
/// (the plane is **skipped** for this packet, `plane_overflow`) when a raw
/// value is outside `[-2^31, 2^31 - 1]`, that is a `phi` outside
/// `(-1024 - 2^-22, 1024 - 2^-22)`, or not finite. Never saturated.
pub fn quantize_phi(phi: &[f64; 3]) -> Option<[i32; 3]> {
    let q = |v: f64| fixed_raw(v, COEF_FRAC).and_then(|r| i32::try_from(r).ok());
    Some([q(phi[0])?, q(phi[1])?, q(phi[2])?])
}

/// The quantized inputs of one packet: where the bit-exact contract starts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct QuantizedPacket {
    /// `H'` as `sQ11.21` raw values, row-major.
    pub h: [i32; 9],
    /// The `k` of `H' = 2^k H` (information only: `X0` does not depend on it).
    pub h_scale_exp: i32,
    /// Per plane, `phi` as `sQ11.21` raw values; `None` = skipped plane.
    pub phi: Vec<Option<[i32; 3]>>,
    /// The events' rectified coordinates `(x, y)`, `sQ9.7` raw, in order.
    pub events: Vec<(i16, i16)>,
}

/// [Quantizing 2, 3] A packet's geometry to fixed point, with its already
/// quantized events (see [`quantize_lut`]). The only `Err` is a degenerate
/// `H`; a plane whose `phi` overflows is `None` in `phi`.
pub fn quantize_packet(geom: &PacketGeometry, events_q: Vec<(i16, i16)>) -> Result<QuantizedPacket, Skip> {
    let (h, h_scale_exp) = quantize_h(&geom.h)?;
    let phi = geom.phi.iter().map(quantize_phi).collect();
    Ok(QuantizedPacket { h, h_scale_exp, phi, events: events_q })
}

// ---------------------------------------------------------------------------
// The bit-exact part: integers only from here on.

/// Why an event gets no canonical coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drop {
    /// [PE_Z0 3] `w' <= 0`: `nonpositive_w`.
    NonPositiveW,
    /// [PE_Z0 5] `X0` or `Y0` outside `sQ9.7`: `canonical_out_of_range`.
    CanonicalOutOfRange,
}

/// [PE_Z0 4] `round_half_away_from_zero(n / d)` for `d > 0`, exactly:
/// `|q| = floor((2 |n| + d) / (2 d))` with the sign of `n`.
///
/// Computed as `q0 = floor(|n| / d)`, `r = |n| mod d`, `|q| = q0 + [2 r >= d]`
/// (the same value: `(2|n| + d) / 2d = q0 + (2r + d) / 2d` and
/// `0 <= (2r + d) / 2d < 3/2`), in `u128`, which cannot overflow for any
/// `i128` operands. `i128` because the caller's `n = |p0| * 2^7` has up to
/// 57 bits and `2 n + d` up to 58, beyond `i64` for general 64-bit operands
/// (the engine's values would fit `i64`; the helper is exact for all).
///
/// # Panics
/// If `d <= 0` (a caller bug: the engine divides by `w' > 0` only).
pub fn round_div_half_away(n: i128, d: i128) -> i128 {
    assert!(d > 0, "round_div_half_away: the divisor {d} is not positive");
    let (m, d) = (n.unsigned_abs(), d.unsigned_abs());
    let (q0, r) = (m / d, m % d);
    // 2r >= d, written without the doubling
    let mag = q0 + u128::from(r >= d - r);
    // mag <= 2^127 (n = i128::MIN, d = 1, then negative): the casts are exact
    if n < 0 {
        (mag as i128).wrapping_neg()
    } else {
        mag as i128
    }
}

/// \[PE_Z0\] Canonical back-projection of one event: `(X0, Y0)` as `sQ9.7`
/// raw values.
///
/// 1. Products `h_ij * e_j`, `e = (x, y, 128)` (`128` is `1` in `sQ9.7`):
///    `32 x 16` bits, 48 bits, `sQ20.28` (`|.| <= 2^46`).
/// 2. Sums `p_i = sum_j h_ij e_j`: 50 bits, `sQ22.28` (`|.| <= 3 * 2^46`).
///    Both exact in `i64`.
/// 3. `w' = p_2 <= 0` (`H` has a positive scale, so `p_2 = c / Z_ev`: the
///    ray meets the plane `Z = z0` at infinity or behind the event camera):
///    dropped, [`Drop::NonPositiveW`].
/// 4. `X0 = round_half_away_from_zero(p_0 * 2^7 / w')`
///    ([`round_div_half_away`]; `n = p_0 * 2^7` has at most 57 bits);
///    `Y0` likewise from `p_1`.
/// 5. `X0` or `Y0` outside `[-32768, 32767]`: dropped,
///    [`Drop::CanonicalOutOfRange`].
pub fn canonical(h: &[i32; 9], x: i16, y: i16) -> Result<(i16, i16), Drop> {
    let e = [i64::from(x), i64::from(y), ONE_Q9_7];
    // each product <= 2^31 * 2^15 = 2^46 in magnitude, each sum <= 3 * 2^46 < 2^63
    let p = |r: usize| i64::from(h[3 * r]) * e[0] + i64::from(h[3 * r + 1]) * e[1] + i64::from(h[3 * r + 2]) * e[2];
    let (p0, p1, w) = (p(0), p(1), p(2));
    if w <= 0 {
        return Err(Drop::NonPositiveW);
    }
    let x0 = round_div_half_away(i128::from(p0) << EVENT_FRAC, i128::from(w));
    let y0 = round_div_half_away(i128::from(p1) << EVENT_FRAC, i128::from(w));
    match (i16::try_from(x0), i16::try_from(y0)) {
        (Ok(a), Ok(b)) => Ok((a, b)),
        _ => Err(Drop::CanonicalOutOfRange),
    }
}

/// `2^27`: one half in `sQ.28`.
const HALF_P: i64 = 1 << (PRODUCT_FRAC - 1);

/// \[PE_Zi\] The nearest voxel of canonical point `(X0, Y0)` (`sQ9.7` raw) on
/// the plane of `phi` (`sQ11.21` raw), `None` outside the plane.
///
/// 1. `phi_a * X0`: `32 x 16` bits, 48 bits, `sQ20.28`.
/// 2. `X_i = phi_a X0 + (phi_bx << 7)`: 49 bits, `sQ21.28` (`|.| < 2^47`), exact in `i64`.
/// 3. `x_i = floor(X_i + 1/2) = (X_i + 2^27) >> 28` (round half up;
///    `-0.5` goes to 0), 21 bits. `y_i` likewise with `phi_by`.
/// 4. `x_i < 0`, `x_i >= dim_x`, `y_i < 0` or `y_i >= dim_y`: no vote,
///    never clamped. Inside, both fit 8 unsigned bits (`dim_x, dim_y <= 256`;
///    larger dimensions are refused by the engine, and here a coordinate
///    above 255 is outside).
pub fn voxel(phi: &[i32; 3], x0: i16, y0: i16, dim_x: usize, dim_y: usize) -> Option<(u8, u8)> {
    let xi = (i64::from(phi[0]) * i64::from(x0) + (i64::from(phi[1]) << EVENT_FRAC) + HALF_P) >> PRODUCT_FRAC;
    let yi = (i64::from(phi[0]) * i64::from(y0) + (i64::from(phi[2]) << EVENT_FRAC) + HALF_P) >> PRODUCT_FRAC;
    let inside = |v: i64, dim: usize| usize::try_from(v).ok().filter(|&v| v < dim).and_then(|v| u8::try_from(v).ok());
    Some((inside(xi, dim_x)?, inside(yi, dim_y)?))
}

/// [Vote execute] +1 at voxel `(x, y)` of plane `z` (index
/// `x + dim_x (y + dim_y z)`, `z < dim_z`), **saturating at 65,535**. Returns
/// the new score.
pub fn vote(dsi: &mut Dsi<u16>, z: usize, (x, y): (u8, u8)) -> u16 {
    let shape = dsi.shape();
    let i = shape.index(usize::from(x), usize::from(y), z);
    let s = &mut dsi.data_mut()[i];
    *s = s.saturating_add(1);
    *s
}

/// PE_Zi and vote execute of one packet's canonical points into one plane
/// (`dim_x * dim_y` scores): exactly [`voxel`] then [`vote`] for each point,
/// in order (the `voting_loop_equals_voxel_and_vote` test checks it). The
/// half is folded into the offsets: `(phi_a X0 + ((phi_bx << 7) + 2^27)) >> 28`
/// is the same integer as [`voxel`]'s. Returns the votes cast.
pub fn vote_plane_quantized(plane: &mut [u16], dim_x: usize, dim_y: usize, phi: &[i32; 3], xs: &[i16], ys: &[i16]) -> u64 {
    let (w, h) = (dim_x.min(MAX_DIM_XY) as u64, dim_y.min(MAX_DIM_XY) as u64);
    let a = i64::from(phi[0]);
    let bx = (i64::from(phi[1]) << EVENT_FRAC) + HALF_P;
    let by = (i64::from(phi[2]) << EVENT_FRAC) + HALF_P;
    let mut votes = 0;
    // (A block form that computes the indices first, as the float engine
    // does, is slower here: there is no 64-bit vector multiply in baseline
    // x86-64, and the scattered votes dominate.)
    for (&x0, &y0) in xs.iter().zip(ys) {
        let xi = (a * i64::from(x0) + bx) >> PRODUCT_FRAC;
        let yi = (a * i64::from(y0) + by) >> PRODUCT_FRAC;
        // a negative coordinate reinterpreted as u64 is >= 2^63: outside
        if (xi as u64) < w && (yi as u64) < h {
            if let Some(s) = plane.get_mut(xi as usize + dim_x * yi as usize) {
                *s = s.saturating_add(1);
                votes += 1;
            }
        }
    }
    votes
}

// ---------------------------------------------------------------------------
// The engine.

/// The counters of the quantized engine, one per drop/skip rule of the
/// document (plus two of information).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct QuantCounts {
    /// Packets dropped because `H` is degenerate: the geometry has none
    /// (the event camera's centre on the plane `Z = z0`) or it is zero or
    /// not finite (packets; their events are `skipped.degenerate_packet`).
    pub degenerate_packet: u64,
    /// Events whose pixel's rectification entry does not fit `sQ9.7`.
    pub rectified_out_of_range: u64,
    /// Plane-packets skipped because `phi` does not fit `sQ11.21`.
    pub plane_overflow: u64,
    /// Events with `w' <= 0`.
    pub nonpositive_w: u64,
    /// Events whose `X0` or `Y0` does not fit `sQ9.7`.
    pub canonical_out_of_range: u64,
    /// Votes cast (voxel inside the plane), saturated or not.
    pub votes: u64,
    /// Voxels at 65,535 in the DSI.
    pub saturated_voxels: u64,
}

impl QuantCounts {
    /// Sums two views' counters.
    pub fn add(&mut self, o: &QuantCounts) {
        self.degenerate_packet += o.degenerate_packet;
        self.rectified_out_of_range += o.rectified_out_of_range;
        self.plane_overflow += o.plane_overflow;
        self.nonpositive_w += o.nonpositive_w;
        self.canonical_out_of_range += o.canonical_out_of_range;
        self.votes += o.votes;
        self.saturated_voxels += o.saturated_voxels;
    }
}

/// Why the quantized engine refuses a DSI shape.
pub fn check_shape(shape: &DsiShape) -> Result<(), String> {
    if shape.dim_x > MAX_DIM_XY || shape.dim_y > MAX_DIM_XY {
        return Err(format!(
            "the quantized engine's voxel coordinates are 8-bit: `emvs.dim_x` and `emvs.dim_y` must be at most {MAX_DIM_XY} (they are {} and {})",
            shape.dim_x, shape.dim_y
        ));
    }
    Ok(())
}

/// Quantizes the prepared packets of one view: events through the
/// quantized rectification table `lut_q` (row-major, `width` wide), `H` and
/// `phi` through [`quantize_packet`]. Counts `degenerate_packet` (packets;
/// the events are added to `degenerate_events`), `rectified_out_of_range`,
/// and the events outside the table (`outside_sensor`). Returns the packets
/// and `(counts, degenerate_events, outside_sensor)`.
pub fn quantize_packets(
    lut_q: &[Option<(i16, i16)>],
    width: u32,
    height: u32,
    prepared: &[PreparedPacket<'_>],
) -> (Vec<QuantizedPacket>, QuantCounts, u64, u64) {
    let mut counts = QuantCounts::default();
    let (mut degenerate_events, mut outside) = (0u64, 0u64);
    let mut out = Vec::with_capacity(prepared.len());
    for p in prepared {
        let mut ev = Vec::with_capacity(p.events.len());
        let mut oor = 0;
        let mut outs = 0;
        for e in p.events {
            let (x, y) = (u32::from(e.x), u32::from(e.y));
            if x >= width || y >= height {
                outs += 1;
                continue;
            }
            match lut_q.get((y * width + x) as usize) {
                Some(Some(q)) => ev.push(*q),
                Some(None) => oor += 1,
                None => outs += 1,
            }
        }
        match quantize_packet(&p.geometry, ev) {
            Ok(q) => {
                counts.rectified_out_of_range += oor;
                outside += outs;
                out.push(q);
            }
            Err(Skip::Degenerate) => {
                counts.degenerate_packet += 1;
                degenerate_events += p.events.len() as u64;
            }
        }
    }
    (out, counts, degenerate_events, outside)
}

/// The quantized DSI of a view's packets (integers only): PE_Z0 for every
/// event ([`canonical`], split over threads by packets), then PE_Zi and the
/// vote for every plane ([`vote_plane_quantized`], split by planes). Each
/// voxel's score is `min(votes, 65535)` whatever the order, so the DSI is
/// the same for any thread count. A packet with fewer `phi` entries than
/// planes gets no votes on the missing planes. Counts `plane_overflow`,
/// `nonpositive_w`, `canonical_out_of_range`, `votes` and `saturated_voxels`.
/// Returns the DSI, the counters and the events that reached PE_Zi.
pub fn quantized_dsi(
    shape: DsiShape,
    packets: &[QuantizedPacket],
    threads: usize,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Dsi<u16>, QuantCounts, u64), String> {
    check_shape(&shape)?;
    let threads = thread_count(threads).max(1);
    let nz = shape.dim_z;
    let mut counts = QuantCounts::default();

    // PE_Z0 per packet: canonical points, in order, dropped events counted.
    let cp = |c: &[QuantizedPacket]| {
        let mut out = Vec::with_capacity(c.len());
        for p in c {
            let (mut xs, mut ys) = (Vec::with_capacity(p.events.len()), Vec::with_capacity(p.events.len()));
            let (mut nonpos, mut oor) = (0u64, 0u64);
            for &(x, y) in &p.events {
                match canonical(&p.h, x, y) {
                    Ok((a, b)) => {
                        xs.push(a);
                        ys.push(b);
                    }
                    Err(Drop::NonPositiveW) => nonpos += 1,
                    Err(Drop::CanonicalOutOfRange) => oor += 1,
                }
            }
            out.push((xs, ys, nonpos, oor));
        }
        out
    };
    let chunk = packets.len().div_ceil(threads).max(1);
    let points: Vec<(Vec<i16>, Vec<i16>, u64, u64)> = if threads == 1 || packets.len() < 2 {
        cp(packets)
    } else {
        std::thread::scope(|s| {
            let handles: Vec<_> = packets.chunks(chunk).map(|c| s.spawn(move || cp(c))).collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                .collect()
        })
    };
    let mut used = 0u64;
    for (xs, _, nonpos, oor) in &points {
        counts.nonpositive_w += nonpos;
        counts.canonical_out_of_range += oor;
        used += xs.len() as u64;
    }
    counts.plane_overflow = packets.iter().map(|p| p.phi.iter().take(nz).filter(|f| f.is_none()).count() as u64).sum();

    // PE_Zi + vote execute, split by planes.
    let mut dsi: Dsi<u16> = Dsi::new(shape);
    let plane_len = shape.plane_len();
    if plane_len == 0 || nz == 0 {
        return Ok((dsi, counts, used));
    }
    // (votes, saturated voxels), summed over the planes
    let totals = Mutex::new((0u64, 0u64));
    let work = |z: usize, plane: &mut [u16]| {
        let mut v = 0;
        for (p, (xs, ys, _, _)) in packets.iter().zip(&points) {
            if let Some(Some(phi)) = p.phi.get(z) {
                v += vote_plane_quantized(plane, shape.dim_x, shape.dim_y, phi, xs, ys);
            }
        }
        // counted while the plane is in cache
        let sat = plane.iter().filter(|&&s| s == u16::MAX).count() as u64;
        if let Ok(mut t) = totals.lock() {
            t.0 += v;
            t.1 += sat;
        }
        progress(1);
    };
    let threads = threads.min(nz);
    if threads == 1 {
        for (z, plane) in dsi.data_mut().chunks_mut(plane_len).enumerate() {
            work(z, plane);
        }
    } else {
        let queue = Mutex::new(dsi.data_mut().chunks_mut(plane_len).enumerate());
        std::thread::scope(|s| {
            for _ in 0..threads {
                s.spawn(|| loop {
                    let next = match queue.lock() {
                        Ok(mut q) => q.next(),
                        Err(_) => None,
                    };
                    match next {
                        Some((z, plane)) => work(z, plane),
                        None => break,
                    }
                });
            }
        });
    }
    (counts.votes, counts.saturated_voxels) = totals.into_inner().unwrap_or_else(|e| e.into_inner());
    Ok((dsi, counts, used))
}

#[cfg(test)]
mod tests {
    //! Hand-worked cases of every rule of `docs/eventor-quantization.md`.

    use super::*;

    /// `2^j` as `f64`.
    fn p2(j: i32) -> f64 {
        ldexp(1.0, j)
    }

    /// The worked example's float `H` (before scaling).
    fn example_h() -> Matrix3<f64> {
        Matrix3::new(1.25, -0.0078125, -40.5, 0.015625, 1.25, 3.3, 0.0009765625, 0.0, 1.0)
    }

    #[test]
    fn worked_example_quantization() {
        // Rectification entry (100.3, 50.75): 12838.4 -> 12838, 6496 exactly.
        assert_eq!(quantize_coord(100.3), Some(12838));
        assert_eq!(quantize_coord(50.75), Some(6496));
        // M = 40.5 = 1.265625 * 2^5: k = 9 - 5 = 4, 40.5 * 16 = 648 < 1023.
        assert_eq!(h_scale_exp(40.5), Some(4));
        let (h, k) = quantize_h(&example_h()).unwrap();
        assert_eq!(k, 4);
        let hex: Vec<String> = h.iter().map(|&v| format!("{:08x}", v as u32)).collect();
        assert_eq!(
            hex,
            ["02800000", "fffc0000", "af000000", "00080000", "02800000", "0699999a", "00008000", "00000000", "02000000"]
        );
        assert_eq!(h, [41943040, -262144, -1358954496, 524288, 41943040, 110729626, 32768, 0, 33554432]);
        // phi = (0.9, -12.34, 7.5): 1887436.8 -> 1887437, -25878855.68 -> -25878856, 15728640.
        let phi = quantize_phi(&[0.9, -12.34, 7.5]).unwrap();
        assert_eq!(phi, [1887437, -25878856, 15728640]);
        assert_eq!(format!("{:08x} {:08x} {:08x}", phi[0] as u32, phi[1] as u32, phi[2] as u32), "001ccccd fe751eb8 00f00000");
    }

    #[test]
    fn worked_example_canonical() {
        let (h, _) = quantize_h(&example_h()).unwrap();
        let (x, y) = (12838i64, 6496i64);
        // products and sums, sQ20.28 and sQ22.28
        assert_eq!([h[0] as i64 * x, h[1] as i64 * y, h[2] as i64 * 128], [538464747520, -1702887424, -173946175488]);
        let p0 = 538464747520 - 1702887424 - 173946175488i64;
        assert_eq!(p0, 362815684608);
        let p1 = h[3] as i64 * x + h[4] as i64 * y + h[5] as i64 * 128;
        assert_eq!(p1, 293366189312);
        let w = h[6] as i64 * x + h[7] as i64 * y + h[8] as i64 * 128;
        assert_eq!(w, 4715642880);
        // X0: n = 46440407629824, floor((2n + d) / 2d) = floor(92885530902528 / 9431285760) = 9848
        assert_eq!(p0 as i128 * 128, 46440407629824);
        assert_eq!(92885530902528i128 / 9431285760, 9848);
        assert_eq!(round_div_half_away(46440407629824, 4715642880), 9848);
        // the RTL's form: floor(2n / d) = 19696, (19696 + 1) >> 1 = 9848
        assert_eq!((2 * 46440407629824i128 / 4715642880, (19696 + 1) >> 1), (19696, 9848));
        assert_eq!(round_div_half_away(37550872231936, 4715642880), 7963);
        assert_eq!(canonical(&h, 12838, 6496), Ok((9848, 7963)));
    }

    #[test]
    fn worked_example_voxel() {
        let phi = [1887437, -25878856, 15728640];
        let xi = 1887437i64 * 9848 + (-25878856i64 << 7);
        assert_eq!((1887437i64 * 9848, -25878856i64 << 7, xi), (18587479576, -3312493568, 15274986008));
        assert_eq!((xi + (1 << 27)) >> 28, 57);
        let yi = 1887437i64 * 7963 + (15728640i64 << 7);
        assert_eq!((1887437i64 * 7963, 15728640i64 << 7, yi), (15029660831, 2013265920, 17042926751));
        assert_eq!((yi + (1 << 27)) >> 28, 63);
        assert_eq!(voxel(&phi, 9848, 7963, 240, 180), Some((57, 63)));
        let shape = DsiShape { dim_x: 240, dim_y: 180, dim_z: 100 };
        assert_eq!(shape.index(57, 63, 37), 1613577);
        let mut dsi = Dsi::new(shape);
        assert_eq!(vote(&mut dsi, 37, (57, 63)), 1);
        assert_eq!(dsi.data()[1613577], 1);
    }

    #[test]
    fn lut_rounding_ties_are_half_away_from_zero() {
        // exact binary fractions: u * 128 is exactly k + 1/2
        assert_eq!(quantize_coord(1.0 / 256.0), Some(1)); // 0.5 -> 1
        assert_eq!(quantize_coord(-1.0 / 256.0), Some(-1)); // -0.5 -> -1
        assert_eq!(quantize_coord(3.0 / 256.0), Some(2)); // 1.5 -> 2
        assert_eq!(quantize_coord(-3.0 / 256.0), Some(-2));
        assert_eq!(quantize_coord(100.0 + 5.0 / 256.0), Some(12803)); // 12802.5 -> 12803
        assert_eq!(quantize_coord(-(100.0 + 5.0 / 256.0)), Some(-12803));
        // just below a tie rounds down
        assert_eq!(quantize_coord(1.0 / 256.0 - p2(-60)), Some(0));
        assert_eq!(quantize_coord(-1.0 / 256.0 + p2(-60)), Some(0));
        assert_eq!(quantize_coord(0.0), Some(0));
        assert_eq!(quantize_coord(-0.0), Some(0));
    }

    #[test]
    fn lut_entries_out_of_range_have_no_entry() {
        // raw must be in [-32768, 32767]: u in (-256.00390625, 255.99609375)
        assert_eq!(quantize_coord(255.99609375), None); // 32767.5 -> 32768
        assert_eq!(quantize_coord(255.99609375 - p2(-44)), Some(32767));
        assert_eq!(quantize_coord(255.9921875), Some(32767));
        assert_eq!(quantize_coord(-256.0), Some(-32768));
        assert_eq!(quantize_coord(-256.00390625), None); // -32768.5 -> -32769
        assert_eq!(quantize_coord(-256.00390625 + p2(-44)), Some(-32768));
        assert_eq!(quantize_coord(1e9), None);
        assert_eq!(quantize_coord(f64::NAN), None);
        assert_eq!(quantize_coord(f64::INFINITY), None);
        assert_eq!(quantize_coord(f64::NEG_INFINITY), None);
        let lut = RectLut { width: 3, height: 1, xy: vec![[1.0, 2.0], [256.0, 2.0], [3.0, -300.0]] };
        assert_eq!(quantize_lut(&lut), vec![Some((128, 256)), None, None]);
    }

    #[test]
    fn h_is_scaled_by_a_power_of_two() {
        // k = the largest integer with M 2^k < 1023
        let cases: &[(f64, i32)] = &[
            (1.0, 9),                         // 512
            (1.0 - p2(-53), 9),               // just below a power of two: 512 - tiny
            (1.0 + p2(-52), 9),               // just above
            (2.0, 8),                         // 512
            (2.0 - p2(-52), 8),               // 1024 - tiny >= 1023 at k = 9
            (2.0 + p2(-51), 8),
            (0.5, 10),
            (1023.0 / 512.0, 8),              // the rule's own boundary: exactly 1023 at k = 9
            (1023.0 / 512.0 - p2(-52), 9),    // just below it
            (1023.0, -1),                     // 1023 is not < 1023
            (1023.0 - p2(-42), 0),
            (1024.0, -1),
            (40.5, 4),
            (1e300, -987),
            (1e-300, 1006),
            (5e-324, 1083),                   // the smallest subnormal, 2^-1074
        ];
        for &(m, k) in cases {
            assert_eq!(h_scale_exp(m), Some(k), "M = {m:e}");
            let s = ldexp(m, k);
            assert!((511.5..1023.0).contains(&s), "M = {m:e}: M 2^k = {s}");
            assert!(ldexp(m, k + 1) >= 1023.0, "M = {m:e}: k is not the largest");
        }
        // M = 0, not finite: degenerate
        assert_eq!(h_scale_exp(0.0), None);
        assert_eq!(h_scale_exp(f64::NAN), None);
        assert_eq!(h_scale_exp(f64::INFINITY), None);
        assert_eq!(quantize_h(&Matrix3::zeros()), Err(Skip::Degenerate));
        let mut bad = Matrix3::identity();
        bad[(1, 2)] = f64::NAN;
        assert_eq!(quantize_h(&bad), Err(Skip::Degenerate));
        bad[(1, 2)] = f64::NEG_INFINITY;
        assert_eq!(quantize_h(&bad), Err(Skip::Degenerate));
        // the largest entry just below the boundary rounds to at most 2^31 - 1 and keeps its sign
        let m = 1023.0 / 512.0 - p2(-52);
        let (raw, k) = quantize_h(&Matrix3::new(-m, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)).unwrap();
        assert_eq!(k, 9);
        assert_eq!(raw[0], -2145386496); // round(-(1023 - 2^-43) 2^21) = -1023 * 2^21
        assert_eq!((raw[4], raw[8]), (1 << 30, 1 << 30));
        // identity: k = 9, 512 * 2^21 = 2^30
        let (raw, k) = quantize_h(&Matrix3::identity()).unwrap();
        assert_eq!((k, raw), (9, [1 << 30, 0, 0, 0, 1 << 30, 0, 0, 0, 1 << 30]));
        // entries far below the largest round to 0 (no underflow issue)
        let (raw, k) = quantize_h(&Matrix3::new(1e300, 1e-300, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)).unwrap();
        assert_eq!(k, -987);
        assert_eq!(&raw[1..], &[0, 0, 0, 0, 0, 0, 0, 0]);
    }

    #[test]
    fn phi_overflow_skips_the_plane() {
        // raw must fit i32: phi in (-1024 - 2^-22, 1024 - 2^-22)
        assert_eq!(quantize_phi(&[1024.0 - p2(-22), 0.0, 0.0]), None); // 2^31 - 1/2 -> 2^31
        assert_eq!(quantize_phi(&[1024.0 - p2(-21), 0.0, 0.0]), Some([i32::MAX, 0, 0]));
        assert_eq!(quantize_phi(&[0.0, 1024.0, 0.0]), None); // phi_bx can pass 1024
        assert_eq!(quantize_phi(&[0.0, 0.0, 2000.0]), None);
        assert_eq!(quantize_phi(&[1.0, -1024.0, 0.0]), Some([1 << 21, i32::MIN, 0]));
        assert_eq!(quantize_phi(&[1.0, -1024.0 - p2(-22), 0.0]), None); // -2^31 - 1/2 -> -2^31 - 1
        assert_eq!(quantize_phi(&[1.0, -1024.0 - p2(-23), 0.0]), Some([1 << 21, i32::MIN, 0]));
        assert_eq!(quantize_phi(&[f64::NAN, 0.0, 0.0]), None);
        assert_eq!(quantize_phi(&[0.75, 10.1, -3.0 / p2(22)]), Some([1572864, 21181235, -2])); // -1.5 -> -2
        // in a packet: only that plane is skipped, then counted and not voted
        let geom = PacketGeometry {
            h: Matrix3::identity(),
            phi: vec![[1.0, 0.0, 0.0], [1.0, 1500.0, 0.0], [1.0, 1.0, 1.0]],
            centre: nalgebra::Vector3::zeros(),
            z0: 5.0,
        };
        let q = quantize_packet(&geom, vec![(128 * 3, 128 * 2)]).unwrap();
        assert_eq!(q.phi, vec![Some([1 << 21, 0, 0]), None, Some([1 << 21, 1 << 21, 1 << 21])]);
        let shape = DsiShape { dim_x: 8, dim_y: 8, dim_z: 3 };
        let (dsi, c, used) = quantized_dsi(shape, &[q], 1, &|_| {}).unwrap();
        assert_eq!((c.plane_overflow, c.votes, used), (1, 2, 1));
        assert_eq!(dsi.get(3, 2, 0), 1);
        assert_eq!(dsi.plane(1).iter().map(|&v| u32::from(v)).sum::<u32>(), 0);
        assert_eq!(dsi.get(4, 3, 2), 1);
    }

    /// `H` raw (sQ11.21) with the given `h00`, `h02`, `h12`, `h22`, `h11 = 1.0`
    /// and zeros elsewhere.
    fn h_raw(h00: i32, h02: i32, h12: i32, h22: i32) -> [i32; 9] {
        [h00, 0, h02, 0, 1 << 21, h12, 0, 0, h22]
    }

    #[test]
    fn nonpositive_w_is_dropped() {
        // w' = h22 * 128 (h20 = h21 = 0)
        assert_eq!(canonical(&h_raw(1 << 21, 0, 0, 0), 100, 100), Err(Drop::NonPositiveW));
        assert_eq!(canonical(&h_raw(1 << 21, 0, 0, -1), 100, 100), Err(Drop::NonPositiveW));
        // w' = 0 exactly from a cancellation: h20 x + h22 128 = 0
        let h = [1 << 21, 0, 0, 0, 1 << 21, 0, 1 << 14, 0, -(1 << 14)];
        assert_eq!(canonical(&h, 128, 5), Err(Drop::NonPositiveW));
        assert_eq!(canonical(&h, 127, 5), Err(Drop::NonPositiveW)); // w' < 0
        // the smallest positive w' divides (and here overflows: X0 = 2^-21 * 128 / 2^-28 ...)
        assert_eq!(canonical(&h, 129, 0), Err(Drop::CanonicalOutOfRange));
        let h1 = [0, 0, 0, 0, 0, 0, 0, 0, 1];
        assert_eq!(canonical(&h1, 5, 5), Ok((0, 0))); // p0 = p1 = 0, w' = 128
    }

    #[test]
    fn canonical_out_of_range_both_sides_and_boundaries() {
        // X0 = 0.5 x + h02 with h22 = 1: exact rationals with 8 fraction bits
        let one = 1 << 21;
        let x_max = 32767i16; // 255.9921875
        // 0.5 * 255.9921875 + 128 = 255.99609375 = 32767.5 steps: rounds to 32768, out
        assert_eq!(canonical(&h_raw(one / 2, 128 << 21, 0, one), x_max, 0), Err(Drop::CanonicalOutOfRange));
        // one raw unit of h02 less (2^-21): just below the boundary, 32767
        assert_eq!(canonical(&h_raw(one / 2, (128 << 21) - 1, 0, one), x_max, 0), Ok((32767, 0)));
        // -256 exactly is in range
        assert_eq!(canonical(&h_raw(one, -(128 << 21), 0, one), -16384, 0), Ok((-32768, 0)));
        // -256.00390625 = -32768.5 steps: rounds to -32769, out
        // (0.5 * -256 - 128 - 2^-8)
        assert_eq!(canonical(&h_raw(one / 2, -(128 << 21) - one / 256, 0, one), i16::MIN, 0), Err(Drop::CanonicalOutOfRange));
        // one raw unit of h02 more: -32768.4999..., in range
        assert_eq!(canonical(&h_raw(one / 2, -(128 << 21) - one / 256 + 1, 0, one), i16::MIN, 0), Ok((-32768, 0)));
        // far outside on both sides, and Y0 alone
        assert_eq!(canonical(&h_raw(4 * one, 0, 0, one), 20000, 0), Err(Drop::CanonicalOutOfRange));
        assert_eq!(canonical(&h_raw(4 * one, 0, 0, one), -20000, 0), Err(Drop::CanonicalOutOfRange));
        assert_eq!(canonical(&h_raw(one, 0, 300 << 21, one), 0, 0), Err(Drop::CanonicalOutOfRange));
        assert_eq!(canonical(&h_raw(one, 0, -300 << 21, one), 0, 0), Err(Drop::CanonicalOutOfRange));
        // the extremes of every operand: exact, no overflow (a debug test run would panic)
        let m = i32::MIN;
        assert_eq!(canonical(&[m; 9], i16::MIN, i16::MIN), Ok((128, 128))); // p0 = p1 = w': X0 = 1
        let h = [m, m, m, m, m, m, i32::MAX, i32::MAX, i32::MAX];
        assert_eq!(canonical(&h, i16::MAX, i16::MAX), Ok((-128, -128))); // -2^31 / (2^31 - 1) -> -1
        assert_eq!(canonical(&[0, 0, 1, 0, 0, -1, 0, 0, i32::MAX], i16::MIN, i16::MAX), Ok((0, 0)));
        // the largest n (|p0| ~ 2^47, n ~ 2^54) over the smallest w' (128)
        let h = [i32::MAX, i32::MAX, i32::MAX, m, m, m, 0, 0, 1];
        assert_eq!(canonical(&h, i16::MAX, i16::MAX), Err(Drop::CanonicalOutOfRange));
        assert_eq!(canonical(&h, i16::MIN, i16::MIN), Err(Drop::CanonicalOutOfRange));
    }

    #[test]
    fn division_rounds_half_away_from_zero() {
        let cases: &[(i128, i128, i128)] = &[
            (5, 2, 3),   // 2.5 -> 3
            (-5, 2, -3), // -2.5 -> -3
            (1, 2, 1),
            (-1, 2, -1),
            (3, 2, 2),
            (-3, 2, -2),
            (6, 4, 2), // 1.5
            (-6, 4, -2),
            (5, 4, 1), // 1.25
            (-5, 4, -1),
            (7, 4, 2), // 1.75
            (-7, 4, -2),
            (0, 7, 0),
            (10, 5, 2),
            (-10, 5, -2),
            (i128::MAX, 1, i128::MAX),
            (i128::MIN, 1, i128::MIN),
            (i128::MAX, 2, 1 << 126), // 2^126 - 1/2 -> 2^126
            (i128::MIN, 2, -(1 << 126)),
            (i128::MIN, i128::MAX, -1),
            (1, i128::MAX, 0),
        ];
        for &(n, d, q) in cases {
            assert_eq!(round_div_half_away(n, d), q, "{n} / {d}");
        }
        // against the document's formula floor((2|n| + d) / 2d) with the sign of n
        for n in -300i128..=300 {
            for d in 1i128..=40 {
                let m = (2 * n.abs() + d) / (2 * d);
                assert_eq!(round_div_half_away(n, d), if n < 0 { -m } else { m }, "{n} / {d}");
            }
        }
        // a tie in the canonical division: X0 = x + 2^-8 = 12800.5 steps -> 12801, and the mirror
        let one = 1 << 21;
        assert_eq!(canonical(&h_raw(one, one / 256, 0, one), 12800, 0), Ok((12801, 0)));
        assert_eq!(canonical(&h_raw(one, -one / 256, 0, one), -12800, 0), Ok((-12801, 0)));
        // tie with w' != 1: X0 = 3 * 128.5 / 3 steps (w' = 3, p0 * 128 = 3 * 128.5 * 2^-7 ...)
        assert_eq!(canonical(&h_raw(3 * one, 3 * one / 256, 0, 3 * one), 1, 0), Ok((2, 0))); // 1.5 -> 2
        assert_eq!(canonical(&h_raw(3 * one, -3 * one / 256, 0, 3 * one), -1, 0), Ok((-2, 0)));
    }

    #[test]
    #[should_panic(expected = "not positive")]
    fn division_by_a_nonpositive_divisor_is_a_bug() {
        round_div_half_away(1, 0);
    }

    /// phi with `phi_a` and `phi_bx` raw, `phi_by = 0`.
    fn vx(a: i32, bx: i32, x0: i16) -> Option<(u8, u8)> {
        voxel(&[a, bx, 0], x0, 0, 240, 180)
    }

    #[test]
    fn voxel_rounds_half_up() {
        let half = 1 << 20; // 0.5 in sQ11.21
        assert_eq!(vx(0, half, 0), Some((1, 0))); // 0.5 -> 1
        assert_eq!(vx(0, 5 * half, 0), Some((3, 0))); // 2.5 -> 3
        assert_eq!(vx(-1, 5 * half, 1), Some((2, 0))); // 2.5 - 2^-28 -> 2
        assert_eq!(vx(0, -half, 0), Some((0, 0))); // -0.5 -> floor(0) = 0: inside
        assert_eq!(vx(-1, -half, 1), None); // -0.5 - 2^-28 -> -1: outside
        assert_eq!(vx(0, -half - 1, 0), None); // -0.5 - 2^-21 (-0.50000048): outside
        assert_eq!(vx(1, -half, 1), Some((0, 0))); // -0.5 + 2^-28 -> 0
        // phi_a X0: 0.75 * 100.25 + 10.1 = 85.2875 -> 85
        assert_eq!(vx(1572864, 21181235, 12832), Some((85, 0)));
        // y rounds the same way
        assert_eq!(voxel(&[0, 0, -half], 0, 0, 240, 180), Some((0, 0)));
        assert_eq!(voxel(&[-1, 0, -half], 0, 1, 240, 180), None);
    }

    #[test]
    fn voxels_outside_the_plane_get_no_vote() {
        let one = 1 << 21;
        let half = one / 2;
        let (w, h) = (240usize, 180usize);
        // last column: 239.4999... inside, 239.5 -> 240 outside (not clamped to 239)
        assert_eq!(voxel(&[0, 239 * one + half - 1, 0], 0, 0, w, h), Some((239, 0)));
        assert_eq!(voxel(&[0, 239 * one + half, 0], 0, 0, w, h), None);
        assert_eq!(voxel(&[0, 0, 179 * one + half - 1], 0, 0, w, h), Some((0, 179)));
        assert_eq!(voxel(&[0, 0, 179 * one + half], 0, 0, w, h), None);
        assert_eq!(voxel(&[0, -half - 1, 0], 0, 0, w, h), None);
        assert_eq!(voxel(&[0, 0, -half - 1], 0, 0, w, h), None);
        // far outside, and the largest DSI: coordinate 255 inside, 256 outside
        assert_eq!(voxel(&[i32::MAX, i32::MAX, i32::MIN], i16::MAX, i16::MIN, w, h), None);
        assert_eq!(voxel(&[0, 255 * one, 255 * one], 0, 0, 256, 256), Some((255, 255)));
        assert_eq!(voxel(&[0, 256 * one, 0], 0, 0, 256, 256), None);
        // the plane loop drops them too: only the inside votes count
        let mut plane = vec![0u16; w * h];
        let xs = [0i16, 1, -1, 2];
        let ys = [0i16; 4];
        // X_i = X0 * 2^-7 + 239.5 - 2^-21: X0 = 0 -> 239, X0 = 1 -> 240 (outside), X0 = -1 -> 239
        let phi = [one, 239 * one + half - 1, 0];
        assert_eq!(vote_plane_quantized(&mut plane, w, h, &phi, &xs, &ys), 2);
        assert_eq!(plane[239], 2);
        assert_eq!(plane.iter().map(|&v| u32::from(v)).sum::<u32>(), 2);
    }

    #[test]
    fn scores_saturate_at_65535() {
        let shape = DsiShape { dim_x: 4, dim_y: 3, dim_z: 2 };
        let mut dsi = Dsi::new(shape);
        for i in 1..=65535u32 {
            assert_eq!(u32::from(vote(&mut dsi, 1, (3, 2))), i);
        }
        assert_eq!(vote(&mut dsi, 1, (3, 2)), 65535);
        assert_eq!(vote(&mut dsi, 1, (3, 2)), 65535);
        assert_eq!(dsi.get(3, 2, 1), 65535);
        // the engine: 70000 events on one voxel of both planes
        let q = QuantizedPacket {
            h: [1 << 21, 0, 0, 0, 1 << 21, 0, 0, 0, 1 << 21],
            h_scale_exp: 0,
            phi: vec![Some([1 << 21, 0, 0]); 2],
            events: vec![(128, 256); 70000],
        };
        let (dsi, c, used) = quantized_dsi(shape, &[q], 2, &|_| {}).unwrap();
        assert_eq!((dsi.get(1, 2, 0), dsi.get(1, 2, 1)), (65535, 65535));
        assert_eq!((c.votes, c.saturated_voxels, used), (140000, 2, 70000));
    }

    /// A small deterministic generator (xorshift64).
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            self.0
        }
    }

    #[test]
    fn voting_loop_equals_voxel_and_vote() {
        let mut r = Rng(5);
        let (w, h) = (37usize, 23usize);
        for _ in 0..40 {
            // phi near (1, small) and some arbitrary ones
            let phi = [
                (1 << 21) + (r.next() % (1 << 19)) as i32 - (1 << 18),
                (r.next() % (60 << 21)) as i32 - (20 << 21),
                (r.next() % (40 << 21)) as i32 - (15 << 21),
            ];
            let xs: Vec<i16> = (0..500).map(|_| (r.next() % (60 * 128)) as i16 - 10 * 128).collect();
            let ys: Vec<i16> = (0..500).map(|_| (r.next() % (40 * 128)) as i16 - 10 * 128).collect();
            let mut plane = vec![0u16; w * h];
            let votes = vote_plane_quantized(&mut plane, w, h, &phi, &xs, &ys);
            let mut dsi = Dsi::new(DsiShape { dim_x: w, dim_y: h, dim_z: 1 });
            let mut n = 0;
            for (&x, &y) in xs.iter().zip(&ys) {
                if let Some(v) = voxel(&phi, x, y, w, h) {
                    vote(&mut dsi, 0, v);
                    n += 1;
                }
            }
            assert_eq!(votes, n);
            assert_eq!(plane, dsi.data());
        }
    }

    #[test]
    fn canonical_is_the_exact_rounding_of_the_rational() {
        // Property: for any raw H and event, canonical() is
        // round_half_away(128 p0 / w') when w' > 0 and it fits, computed here
        // with exact i128 inequalities instead of a division.
        let mut r = Rng(0x9e37_79b9_7f4a_7c15);
        let (mut ok, mut out, mut nonpos) = (0, 0, 0);
        for i in 0..200_000 {
            let pick = |r: &mut Rng| -> i32 {
                match r.next() % 4 {
                    0 => r.next() as i32,                         // anything
                    1 => (r.next() % (1 << 24)) as i32 - (1 << 23), // small
                    2 => [i32::MIN, i32::MAX, 0, 1, -1][(r.next() % 5) as usize],
                    _ => (1 << 21) + (r.next() % 4096) as i32 - 2048, // near 1
                }
            };
            let mut h = [0i32; 9];
            for v in h.iter_mut() {
                *v = pick(&mut r);
            }
            if i % 3 == 0 {
                // a plausible homography: small perspective terms, positive h22
                h[6] = (r.next() % 64) as i32 - 32;
                h[7] = (r.next() % 64) as i32 - 32;
                h[8] = (1 << 21) + (r.next() % (1 << 20)) as i32;
                h[0] = h[8];
                h[4] = h[8];
                h[1] = (r.next() % 4096) as i32 - 2048;
                h[3] = (r.next() % 4096) as i32 - 2048;
                h[2] = (r.next() % (400 << 21)) as i32 - (200 << 21);
                h[5] = (r.next() % (400 << 21)) as i32 - (200 << 21);
            }
            let (x, y) = (r.next() as i16, r.next() as i16);
            let e = [x as i128, y as i128, 128];
            let p = |k: usize| (0..3).map(|j| h[3 * k + j] as i128 * e[j]).sum::<i128>();
            let (p0, p1, w) = (p(0), p(1), p(2));
            let got = canonical(&h, x, y);
            if w <= 0 {
                assert_eq!(got, Err(Drop::NonPositiveW));
                nonpos += 1;
                continue;
            }
            // q is the rounding of t = 128 p / w' iff |2 (128 p - q w')| < w', or
            // = w' (a tie) with q the one away from zero (|q w'| > |128 p|)
            let is_round = |p: i128, q: i128| {
                let e = 128 * p - q * w;
                (2 * e).abs() < w || ((2 * e).abs() == w && e.signum() == -p.signum())
            };
            // the document's range test, independently of the division:
            // out iff 2 * 128 p >= 65535 w' (p >= 0) or 2 * 128 |p| >= 65537 w' (p < 0)
            let in_range = |p: i128| if p >= 0 { 256 * p < 65535 * w } else { 256 * -p < 65537 * w };
            match got {
                Ok((a, b)) => {
                    assert!(is_round(p0, a as i128) && is_round(p1, b as i128), "{h:?} {x} {y}");
                    assert!(in_range(p0) && in_range(p1), "{h:?} {x} {y}");
                    ok += 1;
                }
                Err(Drop::CanonicalOutOfRange) => {
                    assert!(!(in_range(p0) && in_range(p1)), "{h:?} {x} {y}");
                    out += 1;
                }
                Err(Drop::NonPositiveW) => panic!("w' = {w} > 0"),
            }
        }
        assert!(ok > 30_000 && out > 30_000 && nonpos > 30_000, "{ok} in range, {out} out of range, {nonpos} w' <= 0");
    }

    #[test]
    fn voxel_is_the_exact_floor() {
        let mut r = Rng(77);
        for _ in 0..200_000 {
            let phi = [r.next() as i32, r.next() as i32, r.next() as i32];
            let phi = if r.next() % 2 == 0 { [phi[0] >> 10, phi[1] >> 8, phi[2] >> 8] } else { phi };
            let (x0, y0) = (r.next() as i16, r.next() as i16);
            // floor(X + 1/2) with X = (phi_a X0 + phi_b 2^7) / 2^28, via div_euclid
            let f = |b: i32, c: i16| (2 * (phi[0] as i128 * c as i128 + ((b as i128) << 7)) + (1 << 28)).div_euclid(1 << 29);
            let (xi, yi) = (f(phi[1], x0), f(phi[2], y0));
            let want = ((0..240).contains(&xi) && (0..180).contains(&yi)).then_some((xi as u8, yi as u8));
            assert_eq!(voxel(&phi, x0, y0, 240, 180), want);
        }
    }
}
