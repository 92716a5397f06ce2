//! Eventor's PE_Zi and PE array (`slamhdl_cores::eventor`) against the
//! golden model `slamhdl_emvs::quantized::voxel` and the spec's vote address
//! `x + dim_x (y + dim_y z)` (`docs/eventor-quantization.md`, PE_Zi): the
//! stimulus (random `phi` and canonical points, skipped planes, and `phi` /
//! `(X0, Y0)` constructed to put `X_i` or `Y_i` exactly on the boundaries
//! of the rounding and the bounds test), the per-cycle expected outputs
//! (the golden per input, delayed by the declared latency through a shift
//! register that advances with `ce`, zero outputs without a vote), and the
//! runner: every output in every cycle on the DSL simulator, Verilator and
//! Icarus (each on a prefix of the same vectors).

use crate::dsl::{run_cycles, Engine, TestDesign};
use rand::Rng;
use slamhdl_cores::eventor::pe_array::{self, PeArrayParams};
use slamhdl_cores::eventor::pe_zi::{self, PeZiParams};
use slamhdl_emvs::dsi::DsiShape;
use slamhdl_emvs::quantized::voxel;
use slamhdl_hdl::ir::Design;
use std::collections::VecDeque;

/// A finished design as a [`TestDesign`] (no warning allowed).
pub fn test_design(design: Design) -> TestDesign {
    assert!(design.warnings.is_empty(), "warnings: {:?}", design.warnings);
    let top = design.top().clone();
    let port = |p| (top.signal(p).name.clone(), top.signal(p).ty.width);
    TestDesign { inputs: top.inputs().map(port).collect(), outputs: top.outputs().map(port).collect(), design }
}

/// One PE_Zi for a DSI of `p`'s dimensions.
pub fn pe_design(p: &PeZiParams) -> TestDesign {
    test_design(pe_zi::build("t", p).unwrap_or_else(|e| panic!("{e}")))
}

/// The PE array.
pub fn array_design(p: &PeArrayParams) -> TestDesign {
    test_design(pe_array::build("t", p).unwrap_or_else(|e| panic!("{e}")))
}

/// The designs that `rtl_lint` checks.
pub fn all_designs() -> Vec<TestDesign> {
    let pe = PeZiParams { dim_x: 240, dim_y: 180, dim_z: 100 };
    vec![
        pe_design(&pe),
        pe_design(&PeZiParams { dim_x: 1, dim_y: 1, dim_z: 1 }),
        array_design(&PeArrayParams { pe, pe_count: 8 }),
    ]
}

/// One plane of one cycle's input to a PE.
#[derive(Clone, Copy, Debug)]
pub struct PlaneIn {
    /// `phi_a, phi_bx, phi_by`, `sQ11.21` raw.
    pub phi: [i32; 3],
    /// The skip flag.
    pub skip: bool,
}

/// One cycle's input (one plane per PE).
#[derive(Clone, Debug)]
pub struct CycleIn {
    /// The pipeline enable.
    pub ce: bool,
    /// `in_valid`.
    pub valid: bool,
    /// `X0`, `Y0`, `sQ9.7` raw.
    pub x0: i16,
    /// See `x0`.
    pub y0: i16,
    /// The (first) plane index.
    pub z: u32,
    /// One entry per PE.
    pub planes: Vec<PlaneIn>,
}

/// The golden vote of PE `k`: `(x, y, address)` from `voxel` and the DSI's
/// own index (`DsiShape::index`, the spec's `x + dim_x (y + dim_y z)`), or
/// `None`.
pub fn golden_vote(p: &PeZiParams, c: &CycleIn, k: usize) -> Option<(u8, u8, u64)> {
    let z = c.z + k as u32;
    let pl = &c.planes[k];
    if !c.valid || pl.skip || z >= p.dim_z {
        return None;
    }
    let (x, y) = voxel(&pl.phi, c.x0, c.y0, p.dim_x as usize, p.dim_y as usize)?;
    let shape = DsiShape { dim_x: p.dim_x as usize, dim_y: p.dim_y as usize, dim_z: p.dim_z as usize };
    Some((x, y, shape.index(x.into(), y.into(), z as usize) as u64))
}

fn raw(v: i64, w: u32) -> u128 {
    (v as i128 as u128) & ((1u128 << w) - 1)
}

/// The input rows in `td.inputs` order and the expected outputs in
/// `td.outputs` order. Port names: PE_Zi's, or the array's with `_<k>`.
pub fn vectors(td: &TestDesign, p: &PeZiParams, k_count: usize, stim: &[CycleIn]) -> (Vec<Vec<u128>>, Vec<Vec<u128>>) {
    let array = k_count > 1 || td.inputs.iter().any(|(n, _)| n == "phi_a_0");
    let sfx = |n: &str, k: usize| if array { format!("{n}_{k}") } else { n.to_string() };
    let mut inputs = vec![];
    let mut expected = vec![];
    let zero_out: Vec<u128> = vec![0; td.outputs.len()];
    let mut pipe: VecDeque<Vec<u128>> = (0..pe_zi::LATENCY).map(|_| zero_out.clone()).collect();
    for c in stim {
        let row: Vec<u128> = td
            .inputs
            .iter()
            .map(|(n, w)| {
                let w = *w;
                match n.as_str() {
                    "ce" => c.ce as u128,
                    "in_valid" => c.valid as u128,
                    "x0" => raw(c.x0.into(), w),
                    "y0" => raw(c.y0.into(), w),
                    "z" => c.z as u128,
                    _ => {
                        let (base, k) = if array {
                            let (b, k) = n.rsplit_once('_').unwrap();
                            (b, k.parse::<usize>().unwrap())
                        } else {
                            (n.as_str(), 0)
                        };
                        let pl = &c.planes[k];
                        match base {
                            "phi_a" => raw(pl.phi[0].into(), w),
                            "phi_bx" => raw(pl.phi[1].into(), w),
                            "phi_by" => raw(pl.phi[2].into(), w),
                            "skip" => pl.skip as u128,
                            _ => panic!("unknown input {n}"),
                        }
                    }
                }
            })
            .collect();
        inputs.push(row);
        expected.push(pipe.back().unwrap().clone());
        if c.ce {
            let mut out = zero_out.clone();
            for k in 0..k_count {
                let (x, y, a) = golden_vote(p, c, k).map_or((0, 0, 0), |(x, y, a)| (x.into(), y.into(), a.into()));
                let valid = golden_vote(p, c, k).is_some() as u128;
                for (name, val) in [("vote_valid", valid), ("vote_x", x), ("vote_y", y), ("vote_addr", a)] {
                    let n = sfx(name, k);
                    let i = td.outputs.iter().position(|(o, _)| *o == n).unwrap_or_else(|| panic!("no output {n}"));
                    out[i] = val;
                }
            }
            pipe.pop_back();
            pipe.push_front(out);
        }
    }
    (inputs, expected)
}

/// What a run compared: cycles on each engine and the votes among them.
#[derive(Debug, Clone, Copy)]
pub struct RunCounts {
    /// Cycles on the DSL simulator.
    pub dsl: usize,
    /// Cycles on Verilator.
    pub verilator: usize,
    /// Cycles on Icarus.
    pub icarus: usize,
    /// Votes expected over the Verilator run.
    pub votes: usize,
}

/// Runs the vectors: the first `n_dsl` cycles on the DSL simulator (each
/// output compared in each cycle), all on Verilator, the first `n_icarus` on
/// Icarus (no X on a compared bit). Reset is two cycles with every input 0.
pub fn run(td: &TestDesign, tag: &str, inputs: &[Vec<u128>], expected: &[Vec<u128>], n_dsl: usize, n_icarus: usize) -> RunCounts {
    let (n_dsl, n_icarus) = (n_dsl.min(inputs.len()), n_icarus.min(inputs.len()));
    let tag = format!("eventor_{tag}");
    run_cycles(td, Engine::Dsl, &tag, &inputs[..n_dsl], &expected[..n_dsl]);
    run_cycles(td, Engine::Verilator, &tag, inputs, expected);
    run_cycles(td, Engine::Icarus, &tag, &inputs[..n_icarus], &expected[..n_icarus]);
    let valid: Vec<usize> = td.outputs.iter().enumerate().filter(|(_, (n, _))| n.starts_with("vote_valid")).map(|(i, _)| i).collect();
    let votes = expected.iter().map(|e| valid.iter().filter(|&&i| e[i] == 1).count()).sum();
    RunCounts { dsl: n_dsl, verilator: inputs.len(), icarus: n_icarus, votes }
}

// ---------------------------------------------------------------------------
// Stimulus

/// One half in `sQ.28` raw units (`2^27`).
pub const HALF: i64 = 1 << 27;
/// One in `sQ.28` raw units.
pub const ONE: i64 = 1 << 28;

/// The inverse of an odd `a` modulo 128.
fn inv128(a: i64) -> i64 {
    let a = a.rem_euclid(128);
    (1..128).step_by(2).find(|&i| (a * i) % 128 == 1).expect("odd")
}

/// A coordinate `c0` (`sQ9.7` raw) and an offset `b` (`sQ11.21` raw) with
/// `a * c0 + (b << 7) == t` exactly, for an odd `a`; `None` if no such pair
/// fits (then pick another `a`).
pub fn solve(rng: &mut impl Rng, a: i64, t: i64) -> Option<(i16, i32)> {
    let r = (t.rem_euclid(128) * inv128(a)).rem_euclid(128);
    let jmax = ((1i64 << 37) / a.abs() / 128).min(254);
    for _ in 0..8 {
        let j = rng.gen_range(-jmax - 1..=jmax);
        let c0 = r + 128 * j;
        let Ok(c0) = i16::try_from(c0) else { continue };
        let rest = t - a * i64::from(c0);
        debug_assert_eq!(rest.rem_euclid(128), 0);
        if let Ok(b) = i32::try_from(rest / 128) {
            return Some((c0, b));
        }
    }
    None
}

/// A random odd `phi_a`, of a random magnitude up to `2^31`.
pub fn random_a(rng: &mut impl Rng) -> i64 {
    let e = rng.gen_range(0..=31);
    let m: i64 = rng.gen_range(0..(1i64 << e)) | 1;
    let a = if rng.gen() { m } else { -m };
    a.clamp(-(1 << 31) + 1, (1 << 31) - 1) | 1
}

/// `phi` and `(X0, Y0)` with `X_i` and `Y_i` exactly `tx` and `ty`
/// (`sQ21.28` raw): `(phi, x0, y0)`.
pub fn hit(rng: &mut impl Rng, tx: i64, ty: i64) -> ([i32; 3], i16, i16) {
    loop {
        let a = random_a(rng);
        let (Some((x0, bx)), Some((y0, by))) = (solve(rng, a, tx), solve(rng, a, ty)) else { continue };
        let phi = [a as i32, bx, by];
        debug_assert_eq!(i64::from(phi[0]) * i64::from(x0) + (i64::from(bx) << 7), tx);
        return (phi, x0, y0);
    }
}

/// The boundary targets of one axis of a plane of `dim` voxels, with the
/// voxel the golden rule gives (`None`: outside): `-1/2` (0), `-1/2 - 2^-28`
/// (none), `dim - 1/2` (none), `dim - 1/2 - 2^-28` (`dim - 1`), and the ties
/// `k + 1/2` inside (`k + 1`).
pub fn boundaries(dim: u32) -> Vec<(i64, Option<u32>)> {
    let d = i64::from(dim);
    let mut v = vec![(-HALF, Some(0)), (-HALF - 1, None), (d * ONE - HALF, None), (d * ONE - HALF - 1, Some(dim - 1))];
    if dim >= 2 {
        v.push((HALF, Some(1)));
        v.push(((d - 2) * ONE + HALF, Some(dim - 1)));
    }
    v
}

/// A random target inside the plane (voxel known): `(t, voxel)`.
pub fn inside_target(rng: &mut impl Rng, dim: u32) -> (i64, u32) {
    let k = rng.gen_range(0..dim);
    (i64::from(k) * ONE + rng.gen_range(-HALF..HALF), k)
}

/// A random target near the plane, `[-3, dim + 3)`.
pub fn near_target(rng: &mut impl Rng, dim: u32) -> i64 {
    rng.gen_range(-3 * ONE..(i64::from(dim) + 3) * ONE)
}

/// One boundary case: `phi`, `X0`, `Y0` and the voxel the spec gives.
pub type BoundaryCase = ([i32; 3], i16, i16, Option<(u8, u8)>);

/// Boundary cases of `p`'s plane: each x boundary with a y inside, each y
/// boundary with an x inside, and every pair of boundaries; `(phi, x0, y0,
/// expected voxel)`, the expectation checked against the golden.
pub fn boundary_cases(rng: &mut impl Rng, p: &PeZiParams) -> Vec<BoundaryCase> {
    let mut v = vec![];
    let (bx, by) = (boundaries(p.dim_x), boundaries(p.dim_y));
    let mut push = |rng: &mut _, tx: i64, ex: Option<u32>, ty: i64, ey: Option<u32>| {
        let (phi, x0, y0) = hit(rng, tx, ty);
        let want = ex.zip(ey).map(|(x, y)| (x as u8, y as u8));
        assert_eq!(voxel(&phi, x0, y0, p.dim_x as usize, p.dim_y as usize), want, "golden on {phi:?} {x0} {y0}");
        v.push((phi, x0, y0, want));
    };
    for _ in 0..4 {
        for &(tx, ex) in &bx {
            let (ty, ey) = inside_target(rng, p.dim_y);
            push(rng, tx, ex, ty, Some(ey));
        }
        for &(ty, ey) in &by {
            let (tx, ex) = inside_target(rng, p.dim_x);
            push(rng, tx, Some(ex), ty, ey);
        }
        for &(tx, ex) in &bx {
            for &(ty, ey) in &by {
                push(rng, tx, ex, ty, ey);
            }
        }
    }
    v
}

/// `n` random cycles for `k_count` PEs: `ce` 1 with probability 0.8,
/// `in_valid` 0.9, `skip` 1/8 per plane, `z` uniform over its width (so
/// `z >= dim_z` occurs when `dim_z` is not a power of two); per plane, `phi`
/// and `(X0, Y0)` fully random (a quarter: mostly outside), or constructed to
/// land near the plane, inside it, or on a boundary of [`boundary_cases`].
/// In the array all PEs share `(X0, Y0)`, so the constructed cases are for
/// PE 0 and the others get random `phi`.
pub fn stimulus(rng: &mut impl Rng, p: &PeZiParams, k_count: usize, n: usize) -> Vec<CycleIn> {
    let bounds = boundary_cases(rng, p);
    let zmax = (1u32 << p.z_bits()) - 1;
    let mut out = vec![];
    // the boundary cases first, back to back, ce and valid 1
    for (i, &(phi, x0, y0, _)) in bounds.iter().enumerate() {
        let mut planes = vec![PlaneIn { phi, skip: false }];
        planes.extend((1..k_count).map(|_| PlaneIn { phi: rng.gen(), skip: false }));
        out.push(CycleIn { ce: true, valid: true, x0, y0, z: (i as u32) % p.dim_z, planes });
    }
    while out.len() < n {
        let (phi, x0, y0) = match rng.gen_range(0..8) {
            0 | 1 => (rng.gen(), rng.gen(), rng.gen()),
            2 | 3 => {
                let (tx, ty) = (near_target(rng, p.dim_x), near_target(rng, p.dim_y));
                hit(rng, tx, ty)
            }
            4 | 5 => {
                let (tx, _) = inside_target(rng, p.dim_x);
                let (ty, _) = inside_target(rng, p.dim_y);
                hit(rng, tx, ty)
            }
            6 => {
                let (phi, x0, y0, _) = bounds[rng.gen_range(0..bounds.len())];
                (phi, x0, y0)
            }
            _ => {
                // x inside, y near
                let (tx, _) = inside_target(rng, p.dim_x);
                let ty = near_target(rng, p.dim_y);
                hit(rng, tx, ty)
            }
        };
        let mut planes = vec![PlaneIn { phi, skip: rng.gen_range(0..8) == 0 }];
        for _ in 1..k_count {
            // the array's other planes: phi that hits the plane for this (X0, Y0) when it can
            let a = random_a(rng);
            let (tx, _) = inside_target(rng, p.dim_x);
            let (ty, _) = inside_target(rng, p.dim_y);
            let bx = (tx - a * i64::from(x0)) >> 7;
            let by = (ty - a * i64::from(y0)) >> 7;
            let phi = match (i32::try_from(bx), i32::try_from(by)) {
                (Ok(bx), Ok(by)) if rng.gen_range(0..4) != 0 => [a as i32, bx, by],
                _ => rng.gen(),
            };
            planes.push(PlaneIn { phi, skip: rng.gen_range(0..8) == 0 });
        }
        out.push(CycleIn {
            ce: rng.gen_range(0..10) < 8,
            valid: rng.gen_range(0..10) < 9,
            x0,
            y0,
            z: rng.gen_range(0..=zmax),
            planes,
        });
    }
    out
}
