//! Eventor's PE_Zi and PE array (`slamhdl_cores::eventor`) on the DSL
//! simulator, Verilator and Icarus, every output in every cycle against the
//! golden model (`slamhdl_emvs::quantized::voxel` and `DsiShape::index`,
//! delayed by the declared latency): random `phi` and canonical points,
//! skipped planes, stalls, plane indices past `dim_z`, and `X_i`, `Y_i`
//! constructed exactly on the spec's boundaries (`-1/2`, `-1/2 - 2^-28`,
//! `dim - 1/2`, `dim - 1/2 - 2^-28`, ties inside) for 240 x 180, 256 x 256,
//! 1 x 1 and 37 x 5. Yosys `synth_xilinx`: one PE_Zi takes the documented
//! DSP48E1 count; LUTs and FFs are printed (and bounded).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use slamhdl_cores::eventor::pe_array::PeArrayParams;
use slamhdl_cores::eventor::pe_zi::{self, PeZiParams};
use slamhdl_verify::eventor_pe_zi::{array_design, boundaries, boundary_cases, pe_design, run, stimulus, vectors};

fn pe_case(dim_x: u32, dim_y: u32, dim_z: u32, n_verilator: usize, n_dsl: usize, n_icarus: usize, seed: u64) {
    let p = PeZiParams { dim_x, dim_y, dim_z };
    let td = pe_design(&p);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let stim = stimulus(&mut rng, &p, 1, n_verilator);
    let (ins, exp) = vectors(&td, &p, 1, &stim);
    let t = std::time::Instant::now();
    let c = run(&td, &format!("pe_zi_{dim_x}x{dim_y}x{dim_z}"), &ins, &exp, n_dsl, n_icarus);
    eprintln!("PE_Zi {dim_x}x{dim_y}x{dim_z}: {c:?} in {:.1?}", t.elapsed());
    assert!(c.votes > n_verilator / 10, "too few votes: {c:?}");
}

#[test]
fn boundary_cases_give_the_spec_voxels_in_the_golden() {
    // boundary_cases asserts each expectation against the golden
    for (dx, dy) in [(240, 180), (256, 256), (1, 1), (37, 5)] {
        let p = PeZiParams { dim_x: dx, dim_y: dy, dim_z: 1 };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let v = boundary_cases(&mut rng, &p);
        let n = (boundaries(dx).len() + boundaries(dy).len() + boundaries(dx).len() * boundaries(dy).len()) * 4;
        assert_eq!(v.len(), n);
        assert!(v.iter().any(|c| c.3.is_some()) && v.iter().any(|c| c.3.is_none()));
    }
}

#[test]
fn pe_zi_240x180_on_three_engines() {
    pe_case(240, 180, 100, 100_000, 50_000, 20_000, 240);
}

#[test]
fn pe_zi_256x256_on_three_engines() {
    pe_case(256, 256, 256, 100_000, 50_000, 20_000, 256);
}

#[test]
fn pe_zi_1x1_on_three_engines() {
    pe_case(1, 1, 1, 20_000, 10_000, 3_000, 1);
}

#[test]
fn pe_zi_37x5x3_on_three_engines() {
    pe_case(37, 5, 3, 20_000, 10_000, 3_000, 37);
}

fn array_case(dim_x: u32, dim_y: u32, dim_z: u32, k: u32, n_verilator: usize, n_dsl: usize, n_icarus: usize) {
    let pe = PeZiParams { dim_x, dim_y, dim_z };
    let td = array_design(&PeArrayParams { pe, pe_count: k });
    assert_eq!(td.design.top().latency, Some(pe_zi::LATENCY));
    let mut rng = ChaCha8Rng::seed_from_u64(u64::from(k));
    let stim = stimulus(&mut rng, &pe, k as usize, n_verilator);
    let (ins, exp) = vectors(&td, &pe, k as usize, &stim);
    let t = std::time::Instant::now();
    let c = run(&td, &format!("pe_array_{dim_x}x{dim_y}x{dim_z}_k{k}"), &ins, &exp, n_dsl, n_icarus);
    eprintln!("PE array K={k} {dim_x}x{dim_y}x{dim_z}: {c:?} in {:.1?}", t.elapsed());
    assert!(c.votes > n_verilator / 2, "too few votes: {c:?}");
    // planes past the last one that would vote if they existed
    let past = stim
        .iter()
        .filter(|c| c.valid && c.ce)
        .flat_map(|c| (0..k as usize).map(move |i| (c, i)))
        .filter(|(c, i)| {
            let pl = &c.planes[*i];
            c.z + *i as u32 >= dim_z
                && !pl.skip
                && slamhdl_emvs::quantized::voxel(&pl.phi, c.x0, c.y0, dim_x as usize, dim_y as usize).is_some()
        })
        .count();
    eprintln!("  {past} planes past dim_z would have voted");
    if !dim_z.is_multiple_of(k) {
        assert!(past > 100, "{past} cases past the last plane");
    }
}

#[test]
fn pe_array_k8_on_three_engines() {
    array_case(240, 180, 100, 8, 20_000, 10_000, 5_000);
}

#[test]
fn pe_array_k3_past_the_last_plane_on_three_engines() {
    // dim_z = 7: the group z = 6 has planes 6, 7, 8, of which 7 and 8 give no vote
    array_case(37, 5, 7, 3, 20_000, 10_000, 5_000);
}

#[test]
fn parameters_out_of_range_are_elaboration_errors() {
    for (dx, dy, dz) in [(0, 1, 1), (257, 1, 1), (1, 300, 1), (1, 1, 0), (1, 1, 257)] {
        assert!(pe_zi::build("t", &PeZiParams { dim_x: dx, dim_y: dy, dim_z: dz }).is_err());
    }
    let pe = PeZiParams { dim_x: 4, dim_y: 4, dim_z: 4 };
    for k in [0, 33] {
        assert!(slamhdl_cores::eventor::pe_array::build("t", &PeArrayParams { pe, pe_count: k }).is_err());
    }
}

#[test]
fn address_width_follows_the_dimensions() {
    for (dx, dy, dz, w) in [(240, 180, 100, 23), (256, 256, 256, 24), (1, 1, 1, 1), (2, 1, 1, 1), (37, 5, 3, 10)] {
        let td = pe_design(&PeZiParams { dim_x: dx, dim_y: dy, dim_z: dz });
        let a = td.outputs.iter().find(|(n, _)| n == "vote_addr").unwrap();
        assert_eq!(a.1, w, "{dx}x{dy}x{dz}");
    }
}

#[test]
fn yosys_one_pe_zi_and_the_array_of_8() {
    let pe = PeZiParams { dim_x: 240, dim_y: 180, dim_z: 100 };
    let counts = |td: &slamhdl_verify::dsl::TestDesign| {
        let r = slamhdl_verify::dsl::yosys(td);
        (r.dsp48e1, r.lut_total, r.ff)
    };
    let (dsp, lut, ff) = counts(&pe_design(&pe));
    eprintln!("PE_Zi 240x180x100: {dsp} DSP48E1, {lut} LUTs, {ff} FFs");
    assert_eq!(dsp, pe_zi::dsp_count(), "PE_Zi: {dsp} DSP48E1");
    assert!(lut < 400 && ff < 400, "PE_Zi: {lut} LUTs, {ff} FFs");
    let (dsp, lut, ff) = counts(&array_design(&PeArrayParams { pe, pe_count: 8 }));
    eprintln!("PE array K=8 240x180x100: {dsp} DSP48E1, {lut} LUTs, {ff} FFs");
    assert_eq!(dsp, 8 * pe_zi::dsp_count(), "array: {dsp} DSP48E1");
}

#[test]
fn arrays_of_other_parameters_get_their_own_module_names() {
    use slamhdl_hdl::{ModuleBuilder, Ty, Val};
    let a = PeArrayParams { pe: PeZiParams { dim_x: 240, dim_y: 180, dim_z: 100 }, pe_count: 2 };
    let b = PeArrayParams { pe: PeZiParams { dim_x: 37, dim_y: 5, dim_z: 7 }, pe_count: 2 };
    let mut m = ModuleBuilder::new("t_two_arrays");
    let ce = m.input("ce", Ty::bit());
    for (i, p) in [a, b].iter().enumerate() {
        let d = slamhdl_cores::eventor::pe_array::build("t", p).unwrap_or_else(|e| panic!("{e}"));
        let mut ins: Vec<(String, Val)> = vec![("ce".into(), ce.clone())];
        for port in d.top().inputs() {
            let s = d.top().signal(port);
            if s.name != "ce" {
                ins.push((s.name.clone(), m.input(&format!("a{i}_{}", s.name), Ty::new(s.ty.signed, s.ty.width, s.frac))));
            }
        }
        let ins: Vec<(&str, Val)> = ins.iter().map(|(n, v)| (n.as_str(), v.clone())).collect();
        let inst = m.instance(&format!("arr{i}"), &d, &ins);
        m.output_val(&format!("v{i}"), &inst.out("vote_valid_1"));
    }
    let d = m.finish().unwrap_or_else(|e| panic!("{e}"));
    let names: Vec<&str> = d.modules.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names.len(), 5, "{names:?}");
    let uniq: std::collections::BTreeSet<_> = names.iter().collect();
    assert_eq!(uniq.len(), names.len(), "{names:?}");
}

#[test]
fn the_specs_worked_example_on_three_engines() {
    // docs/eventor-quantization.md, "A worked example": X0 = 9848, Y0 = 7963,
    // plane 37 with phi = (1887437, -25878856, 15728640), DSI 240 x 180 x 100
    use slamhdl_verify::eventor_pe_zi::{CycleIn, PlaneIn};
    let p = PeZiParams { dim_x: 240, dim_y: 180, dim_z: 100 };
    let td = pe_design(&p);
    let ex = CycleIn {
        ce: true,
        valid: true,
        x0: 9848,
        y0: 7963,
        z: 37,
        planes: vec![PlaneIn { phi: [1_887_437, -25_878_856, 15_728_640], skip: false }],
    };
    let idle = CycleIn { valid: false, ..ex.clone() };
    let stim: Vec<CycleIn> = std::iter::once(ex).chain(std::iter::repeat_n(idle, 8)).collect();
    let (ins, exp) = vectors(&td, &p, 1, &stim);
    let at = |n: &str| td.outputs.iter().position(|(o, _)| o == n).unwrap();
    let l = pe_zi::LATENCY as usize;
    assert_eq!(
        [exp[l][at("vote_valid")], exp[l][at("vote_x")], exp[l][at("vote_y")], exp[l][at("vote_addr")]],
        [1, 57, 63, 1_613_577]
    );
    assert_eq!(exp.iter().filter(|e| e[at("vote_valid")] == 1).count(), 1);
    run(&td, "pe_zi_worked_example", &ins, &exp, stim.len(), stim.len());
}
