//! The VPI tasks, for Icarus (`vvp -M<dir> -mslamhdl_dram`, the library
//! copied as `<dir>/slamhdl_dram.vpi` by `vpi_module_dir`).
//!
//! The library does not link against libvpi: the `vpi_*` functions are
//! looked up with `dlsym(RTLD_DEFAULT, ..)` when vvp runs the startup
//! routine (`vlog_startup_routines`), so the same library links into the
//! Verilator harness, which never calls them. One model per simulation.
//!
//! | task | arguments |
//! | --- | --- |
//! | `$slamhdl_dram_open(options, image)` | file names (strings); `""` options: the defaults. An error ends the simulation (`$finish(1)`). |
//! | `$slamhdl_dram_outputs(port, arready, rvalid, rdata, rresp, rlast, awready, wready, bvalid, bresp)` | writes what the model drives on `port` this cycle into the regs (`vpi_put_value`, no delay) |
//! | `$slamhdl_dram_clock(port, araddr, arlen, arsize, arburst, arcache, arprot, arvalid, rready, awaddr, awlen, awsize, awburst, awcache, awprot, awvalid, wdata, wstrb, wlast, wvalid, bready)` | stages what the design drives on `port` (any expressions) |
//! | `$slamhdl_dram_edge()`, `$slamhdl_dram_edge(failed)` or `$slamhdl_dram_edge(failed, quiescent)` | one `Dram::clock` with every port staged (each port exactly once since the last edge). With `failed` (a reg): written 1 on a violation, else 0; without it a violation ends the simulation (`$finish(1)`). The violation is printed either way. `quiescent` (a reg) gets `Dram::quiescent()` after the clock. |
//! | `$slamhdl_dram_close(result, final_image, expected)` or with a 4th argument `status` | writes the result JSON and the final image, compares it with the expected image file (each skipped for `""`); `status` (a reg) gets 0 (ok), 1 (violation or image difference) or 2 (error). Failures are printed. Does not end the simulation. |
//!
//! Per cycle (`model.rs`): right after the rising edge, `$slamhdl_dram_outputs`
//! for each port; before the next rising edge (e.g. at the falling edge,
//! once the design has settled), `$slamhdl_dram_clock` for each port, then
//! `$slamhdl_dram_edge`. X or Z in a sampled value is rule R10
//! (`check.rs`); an X/Z bit of `wdata` in a byte whose `wstrb` bit is low is
//! ignored (taken as 0). Registers that are X until the design's reset has
//! been clocked in make VALID X: start calling `$slamhdl_dram_clock` once
//! reset has set them (the same cycle on every engine).

use std::ffi::{c_char, c_int, c_void, CStr};
use std::path::Path;
use std::sync::{Mutex, OnceLock};

use crate::check::{Rule, Violation};
use crate::signals::{Channel, MasterOut};
use crate::{close_files, open_files, Dram};

type VpiHandle = *mut c_void;

const VPI_SYS_TASK: i32 = 1;
const VPI_VECTOR_VAL: i32 = 9;
const VPI_STRING_VAL: i32 = 8;
const VPI_NO_DELAY: i32 = 1;
const VPI_FINISH: i32 = 67;
const VPI_SYS_TF_CALL: i32 = 85;
const VPI_ARGUMENT: i32 = 89;
const VPI_SIZE: i32 = 4;

#[repr(C)]
struct SystfData {
    type_: i32,
    sysfunctype: i32,
    tfname: *const c_char,
    calltf: Option<extern "C" fn(*mut c_char) -> i32>,
    compiletf: Option<extern "C" fn(*mut c_char) -> i32>,
    sizetf: Option<extern "C" fn(*mut c_char) -> i32>,
    user_data: *mut c_char,
}

#[repr(C)]
#[derive(Clone, Copy, Default)]
struct VecVal {
    aval: i32,
    bval: i32,
}

#[repr(C)]
union ValueUnion {
    str_: *mut c_char,
    integer: i32,
    real: f64,
    vector: *mut VecVal,
}

#[repr(C)]
struct Value {
    format: i32,
    value: ValueUnion,
}

type RegisterSystf = unsafe extern "C" fn(*const SystfData) -> VpiHandle;
type HandleFn = unsafe extern "C" fn(i32, VpiHandle) -> VpiHandle;
type ScanFn = unsafe extern "C" fn(VpiHandle) -> VpiHandle;
type GetFn = unsafe extern "C" fn(c_int, VpiHandle) -> i32;
type GetValueFn = unsafe extern "C" fn(VpiHandle, *mut Value);
type PutValueFn = unsafe extern "C" fn(VpiHandle, *mut Value, *mut c_void, i32) -> VpiHandle;
type ControlFn = unsafe extern "C" fn(i32, ...);

struct Vpi {
    register_systf: RegisterSystf,
    handle: HandleFn,
    iterate: HandleFn,
    scan: ScanFn,
    get: GetFn,
    get_value: GetValueFn,
    put_value: PutValueFn,
    control: ControlFn,
}

static VPI: OnceLock<Option<Vpi>> = OnceLock::new();

unsafe fn sym(name: &CStr) -> Option<*mut c_void> {
    let p = libc::dlsym(libc::RTLD_DEFAULT, name.as_ptr());
    (!p.is_null()).then_some(p)
}

fn vpi() -> &'static Vpi {
    VPI.get()
        .and_then(|v| v.as_ref())
        .expect("VPI functions resolved")
}

fn resolve() -> Option<Vpi> {
    macro_rules! load {
        ($name:expr, $ty:ty) => {
            std::mem::transmute::<*mut c_void, $ty>(sym($name)?)
        };
    }
    // SAFETY: the symbols are the simulator's VPI functions, with the
    // signatures of vpi_user.h.
    unsafe {
        Some(Vpi {
            register_systf: load!(c"vpi_register_systf", RegisterSystf),
            handle: load!(c"vpi_handle", HandleFn),
            iterate: load!(c"vpi_iterate", HandleFn),
            scan: load!(c"vpi_scan", ScanFn),
            get: load!(c"vpi_get", GetFn),
            get_value: load!(c"vpi_get_value", GetValueFn),
            put_value: load!(c"vpi_put_value", PutValueFn),
            control: load!(c"vpi_control", ControlFn),
        })
    }
}

struct State {
    dram: Dram,
    staged: Vec<Option<Result<MasterOut, Violation>>>,
    printed: bool,
}

static STATE: Mutex<Option<State>> = Mutex::new(None);

fn finish() {
    // SAFETY: vpi_control(vpiFinish, diagnostic level).
    unsafe { (vpi().control)(VPI_FINISH, 1 as c_int) }
}

fn fail(m: &str) -> i32 {
    eprintln!("slamhdl-dram: {m}");
    finish();
    0
}

/// The task's argument handles.
fn args() -> Vec<VpiHandle> {
    let v = vpi();
    let mut out = Vec::new();
    // SAFETY: VPI calls on the current task call.
    unsafe {
        let call = (v.handle)(VPI_SYS_TF_CALL, std::ptr::null_mut());
        if call.is_null() {
            return out;
        }
        let it = (v.iterate)(VPI_ARGUMENT, call);
        if it.is_null() {
            return out;
        }
        loop {
            let a = (v.scan)(it);
            if a.is_null() {
                break;
            }
            out.push(a);
        }
    }
    out
}

fn get_string(h: VpiHandle) -> String {
    let mut val = Value {
        format: VPI_STRING_VAL,
        value: ValueUnion { integer: 0 },
    };
    // SAFETY: vpi_get_value fills `str_`, valid until the next VPI call.
    unsafe {
        (vpi().get_value)(h, &mut val);
        if val.value.str_.is_null() {
            String::new()
        } else {
            CStr::from_ptr(val.value.str_)
                .to_string_lossy()
                .into_owned()
        }
    }
}

/// The low 128 bits of a value and the mask of its X/Z bits.
fn get_bits(h: VpiHandle) -> (u128, u128) {
    let v = vpi();
    let mut val = Value {
        format: VPI_VECTOR_VAL,
        value: ValueUnion { integer: 0 },
    };
    // SAFETY: vpi_get_value fills `vector` with ceil(size / 32) words.
    unsafe {
        let size = (v.get)(VPI_SIZE, h).max(1) as usize;
        (v.get_value)(h, &mut val);
        let words = size.div_ceil(32).min(4);
        let p = val.value.vector;
        let (mut a, mut x) = (0u128, 0u128);
        for i in 0..words {
            let w = *p.add(i);
            a |= u128::from(w.aval as u32) << (32 * i);
            x |= u128::from(w.bval as u32) << (32 * i);
        }
        if size < 128 {
            let m = (1u128 << size) - 1;
            a &= m;
            x &= m;
        }
        (a & !x, x)
    }
}

fn put_bits(h: VpiHandle, value: u128) {
    let v = vpi();
    // SAFETY: a vector of ceil(size / 32) words, copied by vpi_put_value.
    unsafe {
        let size = (v.get)(VPI_SIZE, h).max(1) as usize;
        let mut words: Vec<VecVal> = (0..size.div_ceil(32))
            .map(|i| VecVal {
                aval: if i < 4 {
                    (value >> (32 * i)) as u32 as i32
                } else {
                    0
                },
                bval: 0,
            })
            .collect();
        let mut val = Value {
            format: VPI_VECTOR_VAL,
            value: ValueUnion {
                vector: words.as_mut_ptr(),
            },
        };
        (v.put_value)(h, &mut val, std::ptr::null_mut(), VPI_NO_DELAY);
    }
}

fn opt_path(s: &str) -> Option<&Path> {
    (!s.is_empty()).then(|| Path::new(s))
}

extern "C" fn open_calltf(_: *mut c_char) -> i32 {
    let a = args();
    if a.len() != 2 {
        return fail("$slamhdl_dram_open(options, image) takes 2 arguments");
    }
    let (o, i) = (get_string(a[0]), get_string(a[1]));
    match open_files(opt_path(&o), Path::new(&i)) {
        Ok(dram) => {
            let n = dram.ports();
            *STATE.lock().unwrap() = Some(State {
                dram,
                staged: vec![None; n],
                printed: false,
            });
            0
        }
        Err(e) => fail(&e.to_string()),
    }
}

fn port_arg(h: VpiHandle, n: usize, task: &str) -> Result<usize, String> {
    let (p, x) = get_bits(h);
    if x != 0 || p >= n as u128 {
        return Err(format!(
            "{task}: port {p} (x mask {x:#x}) is not one of the {n} ports"
        ));
    }
    Ok(p as usize)
}

extern "C" fn outputs_calltf(_: *mut c_char) -> i32 {
    let a = args();
    if a.len() != 10 {
        return fail("$slamhdl_dram_outputs takes 10 arguments (port, arready, rvalid, rdata, rresp, rlast, awready, wready, bvalid, bresp)");
    }
    let guard = STATE.lock().unwrap();
    let Some(st) = guard.as_ref() else {
        drop(guard);
        return fail("$slamhdl_dram_outputs before $slamhdl_dram_open");
    };
    let port = match port_arg(a[0], st.dram.ports(), "$slamhdl_dram_outputs") {
        Ok(p) => p,
        Err(m) => {
            drop(guard);
            return fail(&m);
        }
    };
    let s = st.dram.outputs(port);
    drop(guard);
    let rdata = u128::from(s.rdata[0]) | (u128::from(s.rdata[1]) << 64);
    let vals: [u128; 9] = [
        s.arready.into(),
        s.rvalid.into(),
        rdata,
        s.rresp.into(),
        s.rlast.into(),
        s.awready.into(),
        s.wready.into(),
        s.bvalid.into(),
        s.bresp.into(),
    ];
    for (h, v) in a[1..].iter().zip(vals) {
        put_bits(*h, v);
    }
    0
}

const CLOCK_ARGS: [&str; 20] = [
    "araddr", "arlen", "arsize", "arburst", "arcache", "arprot", "arvalid", "rready", "awaddr",
    "awlen", "awsize", "awburst", "awcache", "awprot", "awvalid", "wdata", "wstrb", "wlast",
    "wvalid", "bready",
];

extern "C" fn clock_calltf(_: *mut c_char) -> i32 {
    let a = args();
    if a.len() != 21 {
        return fail("$slamhdl_dram_clock takes 21 arguments (port, araddr, arlen, arsize, arburst, arcache, arprot, arvalid, rready, awaddr, awlen, awsize, awburst, awcache, awprot, awvalid, wdata, wstrb, wlast, wvalid, bready)");
    }
    let mut guard = STATE.lock().unwrap();
    let Some(st) = guard.as_mut() else {
        drop(guard);
        return fail("$slamhdl_dram_clock before $slamhdl_dram_open");
    };
    let port = match port_arg(a[0], st.dram.ports(), "$slamhdl_dram_clock") {
        Ok(p) => p,
        Err(m) => {
            drop(guard);
            return fail(&m);
        }
    };
    let v: Vec<(u128, u128)> = a[1..].iter().map(|&h| get_bits(h)).collect();
    let val = |i: usize| v[i].0;
    let m = MasterOut {
        araddr: val(0) as u64,
        arlen: val(1) as u8,
        arsize: val(2) as u8,
        arburst: val(3) as u8,
        arcache: val(4) as u8,
        arprot: val(5) as u8,
        arvalid: u8::from(val(6) & 1 == 1),
        rready: u8::from(val(7) & 1 == 1),
        awaddr: val(8) as u64,
        awlen: val(9) as u8,
        awsize: val(10) as u8,
        awburst: val(11) as u8,
        awcache: val(12) as u8,
        awprot: val(13) as u8,
        awvalid: u8::from(val(14) & 1 == 1),
        wdata: [val(15) as u64, (val(15) >> 64) as u64],
        wstrb: val(16) as u16,
        wlast: u8::from(val(17) & 1 == 1),
        wvalid: u8::from(val(18) & 1 == 1),
        bready: u8::from(val(19) & 1 == 1),
    };
    // R10: X/Z on a VALID or READY, or on the payload of a valid channel.
    let strobed: u128 = (0..16)
        .filter(|i| m.wstrb >> i & 1 == 1)
        .map(|i| 0xffu128 << (8 * i))
        .fold(0, |a, b| a | b);
    let mut checks: Vec<(usize, Channel)> = vec![
        (6, Channel::Ar),
        (7, Channel::R),
        (14, Channel::Aw),
        (18, Channel::W),
        (19, Channel::B),
    ];
    if m.arvalid == 1 && v[6].1 == 0 {
        checks.extend((0..6).map(|i| (i, Channel::Ar)));
    }
    if m.awvalid == 1 && v[14].1 == 0 {
        checks.extend((8..14).map(|i| (i, Channel::Aw)));
    }
    if m.wvalid == 1 && v[18].1 == 0 {
        checks.extend([(16, Channel::W), (17, Channel::W)]);
    }
    let mut staged = Ok(m);
    for (i, ch) in checks {
        let x = if i == 15 { v[i].1 & strobed } else { v[i].1 };
        if x != 0 {
            staged = Err(Violation {
                cycle: st.dram.cycle(),
                port,
                channel: ch,
                rule: Rule::UnknownValue,
                detail: format!("{} has X or Z bits (mask {x:#x})", CLOCK_ARGS[i]),
            });
            break;
        }
    }
    if staged.is_ok() && m.wvalid == 1 && v[16].1 == 0 && v[15].1 & strobed != 0 {
        staged = Err(Violation {
            cycle: st.dram.cycle(),
            port,
            channel: Channel::W,
            rule: Rule::UnknownValue,
            detail: format!(
                "wdata has X or Z bits in strobed bytes (mask {:#x})",
                v[15].1 & strobed
            ),
        });
    }
    st.staged[port] = Some(staged);
    0
}

extern "C" fn edge_calltf(_: *mut c_char) -> i32 {
    let a = args();
    if a.len() > 2 {
        return fail("$slamhdl_dram_edge takes 0, 1 or 2 arguments (failed, quiescent)");
    }
    let mut guard = STATE.lock().unwrap();
    let Some(st) = guard.as_mut() else {
        drop(guard);
        return fail("$slamhdl_dram_edge before $slamhdl_dram_open");
    };
    let mut masters = Vec::new();
    for (p, s) in st.staged.iter_mut().enumerate() {
        match s.take() {
            Some(Ok(m)) => masters.push(m),
            Some(Err(v)) => {
                st.dram.fail(v);
                masters.push(MasterOut::default());
            }
            None => {
                drop(guard);
                return fail(&format!(
                    "$slamhdl_dram_edge: no $slamhdl_dram_clock for port {p} since the last edge"
                ));
            }
        }
    }
    let r = st.dram.clock(&masters);
    let failed = r.is_err();
    let quiescent = st.dram.quiescent();
    if let Err(v) = r {
        if !st.printed {
            st.printed = true;
            eprintln!("slamhdl-dram: {v}");
        }
    }
    drop(guard);
    match a.first() {
        Some(&h) => put_bits(h, u128::from(failed)),
        None if failed => finish(),
        None => {}
    }
    if let Some(&h) = a.get(1) {
        put_bits(h, u128::from(quiescent));
    }
    0
}

extern "C" fn close_calltf(_: *mut c_char) -> i32 {
    let a = args();
    if a.len() != 3 && a.len() != 4 {
        return fail(
            "$slamhdl_dram_close(result, final_image, expected[, status]) takes 3 or 4 arguments",
        );
    }
    let s: Vec<String> = a[..3].iter().map(|&h| get_string(h)).collect();
    let Some(st) = STATE.lock().unwrap().take() else {
        return fail("$slamhdl_dram_close before $slamhdl_dram_open");
    };
    let status = match close_files(&st.dram, opt_path(&s[0]), opt_path(&s[1]), opt_path(&s[2])) {
        Ok(r) => {
            crate::report(&r);
            u128::from(!r.ok)
        }
        Err(e) => {
            eprintln!("slamhdl-dram: {e}");
            2
        }
    };
    if let Some(&h) = a.get(3) {
        put_bits(h, status);
    }
    0
}

extern "C" fn register() {
    let v = VPI.get_or_init(resolve);
    let Some(v) = v.as_ref() else {
        eprintln!(
            "slamhdl-dram: the VPI functions (vpi_register_systf, ..) are not in the process"
        );
        return;
    };
    let tasks: [(&'static CStr, extern "C" fn(*mut c_char) -> i32); 5] = [
        (c"$slamhdl_dram_open", open_calltf),
        (c"$slamhdl_dram_outputs", outputs_calltf),
        (c"$slamhdl_dram_clock", clock_calltf),
        (c"$slamhdl_dram_edge", edge_calltf),
        (c"$slamhdl_dram_close", close_calltf),
    ];
    for (name, f) in tasks {
        let d = SystfData {
            type_: VPI_SYS_TASK,
            sysfunctype: 0,
            tfname: name.as_ptr(),
            calltf: Some(f),
            compiletf: None,
            sizetf: None,
            user_data: std::ptr::null_mut(),
        };
        // SAFETY: vpi_register_systf copies the struct; the name is static.
        unsafe {
            (v.register_systf)(&d);
        }
    }
}

/// The VPI startup table that vvp reads from a module.
#[no_mangle]
#[used]
pub static vlog_startup_routines: [Option<extern "C" fn()>; 2] = [Some(register), None];
