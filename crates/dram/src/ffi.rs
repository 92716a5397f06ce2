//! The C ABI (`include/slamhdl_dram.h`), for the Verilator C++ harness.
//! Same semantics as the Rust API: per cycle, `slamhdl_dram_outputs` for
//! each port, evaluate the design, `slamhdl_dram_clock` with every port's
//! outputs, clock the design (`model.rs`, "The per-cycle calling order").
//! No function unwinds into C: a panic becomes an error return.

use std::cell::RefCell;
use std::ffi::{c_char, c_int, c_uint, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use crate::signals::{MasterOut, SlaveOut};
use crate::{close_files, open_files, report, Dram};

/// The opaque handle of the C ABI.
pub struct Handle {
    dram: Dram,
    violation: Option<CString>,
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_error(m: &str) {
    let c = CString::new(m.replace('\0', " ")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = c);
}

/// A path argument: `None` for NULL or "".
unsafe fn path(p: *const c_char) -> Option<PathBuf> {
    if p.is_null() {
        return None;
    }
    let s = CStr::from_ptr(p).to_string_lossy().into_owned();
    (!s.is_empty()).then(|| PathBuf::from(s))
}

/// The message of the last failed call on this thread ("" if none).
#[no_mangle]
pub extern "C" fn slamhdl_dram_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// Opens a model: options JSON file (NULL or "": the defaults) and image
/// file. NULL on error (`slamhdl_dram_last_error`).
///
/// # Safety
/// The arguments are NULL or NUL-terminated strings.
#[no_mangle]
pub unsafe extern "C" fn slamhdl_dram_open(
    options_json_path: *const c_char,
    image_path: *const c_char,
) -> *mut Handle {
    let r = catch_unwind(|| {
        let Some(image) = path(image_path) else {
            return Err("slamhdl_dram_open: no image path".to_string());
        };
        open_files(path(options_json_path).as_deref(), &image).map_err(|e| e.to_string())
    });
    match r {
        Ok(Ok(dram)) => Box::into_raw(Box::new(Handle {
            dram,
            violation: None,
        })),
        Ok(Err(m)) => {
            set_error(&m);
            std::ptr::null_mut()
        }
        Err(_) => {
            set_error("slamhdl_dram_open: panic");
            std::ptr::null_mut()
        }
    }
}

/// The number of ports (0 for NULL).
///
/// # Safety
/// `h` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn slamhdl_dram_ports(h: *const Handle) -> c_uint {
    h.as_ref().map_or(0, |h| h.dram.ports() as c_uint)
}

/// The current cycle (`clock` calls so far).
///
/// # Safety
/// `h` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn slamhdl_dram_cycle(h: *const Handle) -> u64 {
    h.as_ref().map_or(0, |h| h.dram.cycle())
}

/// 1 when nothing is in flight (`Dram::quiescent`), else 0.
///
/// # Safety
/// `h` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn slamhdl_dram_quiescent(h: *const Handle) -> c_int {
    h.as_ref().map_or(0, |h| c_int::from(h.dram.quiescent()))
}

/// Writes what the model drives on `port` this cycle into `*out`.
/// 0, or -1 for a bad handle, pointer or port.
///
/// # Safety
/// `h` is NULL or a live handle, `out` NULL or writable.
#[no_mangle]
pub unsafe extern "C" fn slamhdl_dram_outputs(
    h: *const Handle,
    port: c_uint,
    out: *mut SlaveOut,
) -> c_int {
    let (Some(h), false) = (h.as_ref(), out.is_null()) else {
        set_error("slamhdl_dram_outputs: NULL argument");
        return -1;
    };
    if port as usize >= h.dram.ports() {
        set_error(&format!(
            "slamhdl_dram_outputs: port {port} of {}",
            h.dram.ports()
        ));
        return -1;
    }
    *out = h.dram.outputs(port as usize);
    0
}

/// One cycle: `masters[0..nports]` are the ports' master outputs. 0, 1 on a
/// protocol violation (`slamhdl_dram_violation`; every later call returns
/// 1), -1 for a bad argument (`nports` must be the port count).
///
/// # Safety
/// `h` is NULL or a live handle; `masters` points at `nports` structs.
#[no_mangle]
pub unsafe extern "C" fn slamhdl_dram_clock(
    h: *mut Handle,
    masters: *const MasterOut,
    nports: c_uint,
) -> c_int {
    let (Some(h), false) = (h.as_mut(), masters.is_null()) else {
        set_error("slamhdl_dram_clock: NULL argument");
        return -1;
    };
    if nports as usize != h.dram.ports() {
        set_error(&format!(
            "slamhdl_dram_clock: nports = {nports}, the model has {} ports",
            h.dram.ports()
        ));
        return -1;
    }
    let ms = std::slice::from_raw_parts(masters, nports as usize);
    match catch_unwind(AssertUnwindSafe(|| h.dram.clock(ms))) {
        Ok(Ok(())) => 0,
        Ok(Err(v)) => {
            if h.violation.is_none() {
                h.violation = CString::new(v.to_string()).ok();
            }
            1
        }
        Err(_) => {
            set_error("slamhdl_dram_clock: panic");
            -1
        }
    }
}

/// The violation's message, or NULL if none (valid until close).
///
/// # Safety
/// `h` is NULL or a live handle.
#[no_mangle]
pub unsafe extern "C" fn slamhdl_dram_violation(h: *const Handle) -> *const c_char {
    match h.as_ref().and_then(|h| h.violation.as_ref()) {
        Some(c) => c.as_ptr(),
        None => std::ptr::null(),
    }
}

/// Writes the result JSON to `result_path` and the final image to
/// `final_image_path`, compares the final image with the image file
/// `expected_image_path` (each skipped when NULL or ""), prints a failure
/// to stderr, and frees the handle. 0 when the run is ok, 1 on a violation
/// or an image difference, -1 on an error (`slamhdl_dram_last_error`).
///
/// # Safety
/// `h` is NULL or a live handle (not used afterwards); paths NULL or
/// NUL-terminated.
#[no_mangle]
pub unsafe extern "C" fn slamhdl_dram_close(
    h: *mut Handle,
    result_path: *const c_char,
    final_image_path: *const c_char,
    expected_image_path: *const c_char,
) -> c_int {
    if h.is_null() {
        set_error("slamhdl_dram_close: NULL handle");
        return -1;
    }
    let h = Box::from_raw(h);
    let (r, f, e) = (
        path(result_path),
        path(final_image_path),
        path(expected_image_path),
    );
    let res = catch_unwind(AssertUnwindSafe(|| {
        close_files(&h.dram, r.as_deref(), f.as_deref(), e.as_deref())
    }));
    match res {
        Ok(Ok(r)) => {
            report(&r);
            c_int::from(!r.ok)
        }
        Ok(Err(e)) => {
            set_error(&e.to_string());
            -1
        }
        Err(_) => {
            set_error("slamhdl_dram_close: panic");
            -1
        }
    }
}
