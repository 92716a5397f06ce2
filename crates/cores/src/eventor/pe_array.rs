//! The PE_Zi array of Eventor (DAC 2022, `000_634bd837200f18e6.txt`: the
//! data allocator gives one canonical point to K PE_Zi at once, each with
//! the `phi` of its own plane): `pe_count` = K instances of
//! [`super::pe_zi`], fed with the same `(X0, Y0)` and K consecutive planes
//! `z, z + 1, .., z + K - 1`, giving up to K votes per clock, each with its
//! valid bit. Latency: [`super::pe_zi::LATENCY`], as one PE.
//!
//! Ports: `ce`, `in_valid`, `x0`, `y0` (`sQ9.7`) and `z` (the first plane,
//! `u(bits(dim_z - 1))`) are shared; per PE `k` in `0..K`: inputs
//! `phi_a_<k>`, `phi_bx_<k>`, `phi_by_<k>` (`sQ11.21`) and `skip_<k>`;
//! outputs `vote_valid_<k>`, `vote_x_<k>`, `vote_y_<k>` (`u8`) and
//! `vote_addr_<k>` (`u(addr_bits)`), as PE_Zi's. PE `k` gets the plane
//! `z + k`; a plane `z + k >= dim_z` (the last group of a DSI whose depth is
//! not a multiple of K) gives no vote, whatever its `skip_<k>`.

use super::pe_zi::{self, PeZiParams};
use slamhdl_hdl::ir::Design;
use slamhdl_hdl::{ElabError, ModuleBuilder, Ty, Val};

/// The largest `pe_count`.
pub const MAX_PE_COUNT: u32 = 32;

/// The elaboration parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PeArrayParams {
    /// The DSI's dimensions (every PE's).
    pub pe: PeZiParams,
    /// K, the number of PE_Zi, 1 to 32.
    pub pe_count: u32,
}

/// The array module `<prefix>_eventor_pe_array`; the PE's latency declared.
pub fn build(prefix: &str, p: &PeArrayParams) -> Result<Design, ElabError> {
    let mut m = ModuleBuilder::new(&format!("{prefix}_eventor_pe_array"));
    m.set_doc("Eventor PE_Zi array: K PE_Zi on one canonical point and K consecutive planes.");
    m.set_latency(pe_zi::LATENCY);
    if !(1..=MAX_PE_COUNT).contains(&p.pe_count) {
        m.error(format!("PE array: pe_count = {} is outside 1..={MAX_PE_COUNT}", p.pe_count));
        return m.finish();
    }
    let pe = pe_zi::build(prefix, &p.pe)?;
    let zb = p.pe.z_bits();
    let ce = m.input("ce", Ty::bit());
    let in_valid = m.input("in_valid", Ty::bit());
    let x0 = m.input("x0", Ty::sq(9, 7));
    let y0 = m.input("y0", Ty::sq(9, 7));
    let z = m.input("z", Ty::u(zb));
    for k in 0..p.pe_count {
        let a = m.input(&format!("phi_a_{k}"), Ty::sq(11, 21));
        let bx = m.input(&format!("phi_bx_{k}"), Ty::sq(11, 21));
        let by = m.input(&format!("phi_by_{k}"), Ty::sq(11, 21));
        let skip = m.input(&format!("skip_{k}"), Ty::bit());
        let (zk, skip) = if k == 0 {
            (z.clone(), skip)
        } else {
            let zk = &z + &Val::uint(6, k.into());
            let past = zk.ge(&Val::uint(9, p.pe.dim_z.into()));
            (zk.bits(0, zb), &skip | &past)
        };
        let inst = m.instance(
            &format!("pe_{k}"),
            &pe,
            &[
                ("ce", ce.clone()),
                ("in_valid", in_valid.clone()),
                ("x0", x0.clone()),
                ("y0", y0.clone()),
                ("phi_a", a),
                ("phi_bx", bx),
                ("phi_by", by),
                ("skip", skip),
                ("z", zk),
            ],
        );
        for o in ["vote_valid", "vote_x", "vote_y", "vote_addr"] {
            m.output_val(&format!("{o}_{k}"), &inst.out(o));
        }
    }
    m.finish()
}
