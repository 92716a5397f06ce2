//! The EKF covariance update `P - K Z K^T` (`design.core = "kzkt"`, issue
//! 13; `docs/kzkt.md`): its table `[kzkt]` and its fields. Whether the
//! memories fit the Zynq-7020's block RAM depends on the RTL's layout and is
//! checked by `slamhdl-gen`, naming `kzkt.n`.

use serde::Serialize;
use toml_edit::TableLike;

use crate::reader::TomlReader;
use crate::spec::{read_table, BoolField, ChoiceField, CrossError, FieldSpec, IntField, TableSpec};

/// The tables that apply only to this core.
pub const TABLE_NAMES: &[&str] = &["kzkt"];

/// The `[kzkt]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct KzktConfig {
    /// `kzkt.n`: the state size (`7 N + 19` for `N` landmarks).
    pub n: u32,
    /// `kzkt.pe_count`: the PEs.
    pub pe_count: u32,
    /// `kzkt.mode`: `"ieee"` or `"flush_to_zero"`.
    pub mode: &'static str,
    /// `kzkt.symmetric`: only `i <= j` computed, `out_ji = out_ij`.
    pub symmetric: bool,
}

impl KzktConfig {
    /// Whether the mode is flush-to-zero.
    pub fn flush_to_zero(&self) -> bool {
        self.mode == "flush_to_zero"
    }
}

/// `kzkt.n` — integer, default `159`, allowed `1..=1024`. The EKF state
/// size `n` (`7 N + 19` for `N` landmarks: 159 for the paper's 20); `P` is
/// `n x n`. `slamhdl-gen` refuses an `n` whose `P` does not fit the
/// Zynq-7020's block RAM with this `pe_count`.
pub const KZKT_N: IntField = IntField {
    table: "kzkt",
    key: "n",
    range: 1..=1024,
    power_of_two: false,
    default: Some(159),
    meaning: "EKF state size n (7 N + 19 for N landmarks; P is n x n, held in block RAM; generation time)",
};

/// `kzkt.pe_count` — integer, default `4`, allowed `1..=16`. The PEs, each
/// two multipliers, an adder and a subtractor (the paper has 4).
pub const KZKT_PE_COUNT: IntField = IntField {
    table: "kzkt",
    key: "pe_count",
    range: 1..=16,
    power_of_two: false,
    default: Some(4),
    meaning: "PEs of two multipliers, an adder and a subtractor each, one entry per clock each (generation time)",
};

/// `kzkt.mode` — string, default `"ieee"`, one of `"ieee"`,
/// `"flush_to_zero"`. The binary32 arithmetic: IEEE 754 with subnormals,
/// or subnormal inputs and results as zeros (Xilinx's Floating-Point
/// Operator without denormals), `docs/kzkt.md`.
pub const KZKT_MODE: ChoiceField = ChoiceField {
    table: "kzkt",
    key: "mode",
    options: &["ieee", "flush_to_zero"],
    default: Some("ieee"),
    meaning: "binary32 arithmetic: \"ieee\" (subnormals) or \"flush_to_zero\" (generation time)",
};

/// `kzkt.symmetric` — boolean, default `false`. Compute only `out_ij` with
/// `i <= j` and send `out_ji = out_ij`: `P` stays exactly symmetric and an
/// update takes about half the clocks.
pub const KZKT_SYMMETRIC: BoolField = BoolField {
    table: "kzkt",
    key: "symmetric",
    default: Some(false),
    meaning: "compute only i <= j and mirror it: P exactly symmetric, about half the clocks (generation time)",
};

/// The core's own tables, for the schema.
pub const TABLES: &[TableSpec] = &[TableSpec {
    name: "kzkt",
    required: "optional (core `kzkt` only)",
    meaning: "the EKF covariance update P - K Z K^T on an array of binary32 PEs \
              ([docs/kzkt.md](../../docs/kzkt.md))",
}];

/// The fields of its own tables, in document order.
pub const FIELDS: &[FieldSpec] =
    &[FieldSpec::Int(&KZKT_N), FieldSpec::Int(&KZKT_PE_COUNT), FieldSpec::Choice(&KZKT_MODE), FieldSpec::Bool(&KZKT_SYMMETRIC)];

/// Reads the core's tables from the file's `root`. `None` after a
/// diagnostic.
pub fn read(r: &mut TomlReader<'_>, root: &dyn TableLike, _chosen: bool) -> Option<KzktConfig> {
    let t = read_table(r, root, FIELDS, "kzkt", false);
    let n = KZKT_N.read(r, t.as_ref());
    let pe_count = KZKT_PE_COUNT.read(r, t.as_ref());
    let mode = KZKT_MODE.read(r, t.as_ref());
    let symmetric = KZKT_SYMMETRIC.read(r, t.as_ref());
    let u = |v: i64| u32::try_from(v).ok();
    Some(KzktConfig { n: u(n?)?, pe_count: u(pe_count?)?, mode: mode?, symmetric: symmetric? })
}

/// Sets the integer field `field` (dotted) to `value`, already checked
/// against the field's range; `false` when the core has no such field.
pub fn set_int(c: &mut KzktConfig, field: &str, value: i64) -> bool {
    match field {
        "kzkt.n" => c.n = value as u32,
        "kzkt.pe_count" => c.pe_count = value as u32,
        _ => return false,
    }
    true
}

/// The rules between fields that `c` violates: none here (the block RAM
/// limit is the generator's, which knows the layout).
pub fn cross_errors(_c: &KzktConfig) -> Vec<CrossError> {
    Vec::new()
}
