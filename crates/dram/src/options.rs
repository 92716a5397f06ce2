//! `DramOptions`: every number of the model, with the defaults of a
//! Zynq-7020 HP port into DDR3-1066 x32 at a 130 MHz fabric clock.
//!
//! The options are read from JSON (`serde`); a missing field takes its
//! default, an unknown field is an error. `validate()` states the range of
//! each field; `Dram::new` calls it.

use serde::{Deserialize, Serialize};

use crate::DramError;

/// The model's options. All fields have defaults (`DramOptions::default()`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DramOptions {
    /// Number of AXI ports, 1 to 4.
    pub ports: usize,
    /// Address width A in bits (`araddr`/`awaddr`), 12 to 64. The model
    /// itself only checks addresses against the memory image; the engines
    /// use it for the port width.
    pub addr_width: u32,
    /// Data width D in bits: 32, 64 or 128. `arsize`/`awsize` must be
    /// `log2(D / 8)`.
    pub data_width: u32,
    /// Longest INCR burst in beats (`arlen + 1`), 1 to 256 (default 16).
    pub max_burst: u32,
    /// Outstanding reads per port (AR accepted, last R beat not yet taken),
    /// 1 to 64.
    pub max_outstanding_reads: u32,
    /// Outstanding writes per port (AW accepted, B not yet taken), 1 to 64.
    /// It also bounds the W bursts that may arrive ahead of their AW.
    pub max_outstanding_writes: u32,
    /// Bytes of one DDR block (one slot), a power of two, at least D / 8 and
    /// at most 4096 (default 32).
    pub block_bytes: u64,
    /// Blocks the DDR serves per cycle over all ports, 1 to 16 (default 1).
    pub slots_per_cycle: u32,
    /// Cycles from an AR handshake to the earliest first R beat (default 40).
    pub read_latency: u64,
    /// Cycles from the last W beat to the earliest B (default 20).
    pub write_latency: u64,
    /// Seed of every random draw (stalls and extra latency).
    pub seed: u64,
    /// Probability, per burst, of extra read latency, 0 to 1.
    pub read_extra_prob: f64,
    /// The extra read latency is uniform in 1..=this many cycles.
    pub read_extra_max: u64,
    /// Probability, per burst, of extra write (B) latency, 0 to 1.
    pub write_extra_prob: f64,
    /// The extra write latency is uniform in 1..=this many cycles.
    pub write_extra_max: u64,
    /// Probability, per port and cycle, that `arready` is held low, 0 to <1.
    pub ar_stall_prob: f64,
    /// Probability, per port and cycle, that `awready` is held low, 0 to <1.
    pub aw_stall_prob: f64,
    /// Probability, per port and cycle, that `wready` is held low, 0 to <1.
    pub w_stall_prob: f64,
}

impl Default for DramOptions {
    fn default() -> Self {
        DramOptions {
            ports: 1,
            addr_width: 32,
            data_width: 64,
            max_burst: 16,
            max_outstanding_reads: 8,
            max_outstanding_writes: 8,
            block_bytes: 32,
            slots_per_cycle: 1,
            read_latency: 40,
            write_latency: 20,
            seed: 0,
            read_extra_prob: 0.0,
            read_extra_max: 0,
            write_extra_prob: 0.0,
            write_extra_max: 0,
            ar_stall_prob: 0.0,
            aw_stall_prob: 0.0,
            w_stall_prob: 0.0,
        }
    }
}

impl DramOptions {
    /// Bytes per beat (D / 8).
    pub fn data_bytes(&self) -> u64 {
        u64::from(self.data_width / 8)
    }

    /// The `arsize`/`awsize` every burst must carry: `log2(D / 8)`.
    pub fn axsize(&self) -> u8 {
        self.data_bytes().trailing_zeros() as u8
    }

    /// Reads options from a JSON file (missing fields take their defaults),
    /// then validates them.
    pub fn from_json_file(path: &std::path::Path) -> Result<Self, DramError> {
        let text = std::fs::read_to_string(path).map_err(|e| DramError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_json(&text).map_err(|e| match e {
            DramError::Options(m) => DramError::Options(format!("{}: {m}", path.display())),
            other => other,
        })
    }

    /// Reads options from JSON text, then validates them.
    pub fn from_json(text: &str) -> Result<Self, DramError> {
        let opts: DramOptions =
            serde_json::from_str(text).map_err(|e| DramError::Options(e.to_string()))?;
        opts.validate()?;
        Ok(opts)
    }

    /// Checks every field's range; the error names the field, its value and
    /// the range.
    pub fn validate(&self) -> Result<(), DramError> {
        fn bad(field: &str, value: impl std::fmt::Display, rule: &str) -> DramError {
            DramError::Options(format!("{field} = {value}: {rule}"))
        }
        if !(1..=4).contains(&self.ports) {
            return Err(bad("ports", self.ports, "must be 1 to 4"));
        }
        if !(12..=64).contains(&self.addr_width) {
            return Err(bad("addr_width", self.addr_width, "must be 12 to 64"));
        }
        if ![32, 64, 128].contains(&self.data_width) {
            return Err(bad("data_width", self.data_width, "must be 32, 64 or 128"));
        }
        if !(1..=256).contains(&self.max_burst) {
            return Err(bad("max_burst", self.max_burst, "must be 1 to 256"));
        }
        if !(1..=64).contains(&self.max_outstanding_reads) {
            return Err(bad(
                "max_outstanding_reads",
                self.max_outstanding_reads,
                "must be 1 to 64",
            ));
        }
        if !(1..=64).contains(&self.max_outstanding_writes) {
            return Err(bad(
                "max_outstanding_writes",
                self.max_outstanding_writes,
                "must be 1 to 64",
            ));
        }
        if !self.block_bytes.is_power_of_two()
            || self.block_bytes < self.data_bytes()
            || self.block_bytes > 4096
        {
            return Err(bad(
                "block_bytes",
                self.block_bytes,
                "must be a power of two, at least data_width / 8 and at most 4096",
            ));
        }
        if !(1..=16).contains(&self.slots_per_cycle) {
            return Err(bad(
                "slots_per_cycle",
                self.slots_per_cycle,
                "must be 1 to 16",
            ));
        }
        if self.read_latency > 1_000_000 {
            return Err(bad(
                "read_latency",
                self.read_latency,
                "must be at most 1000000",
            ));
        }
        if self.write_latency > 1_000_000 {
            return Err(bad(
                "write_latency",
                self.write_latency,
                "must be at most 1000000",
            ));
        }
        for (field, p) in [
            ("read_extra_prob", self.read_extra_prob),
            ("write_extra_prob", self.write_extra_prob),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(bad(field, p, "must be 0 to 1"));
            }
        }
        for (field, p) in [
            ("ar_stall_prob", self.ar_stall_prob),
            ("aw_stall_prob", self.aw_stall_prob),
            ("w_stall_prob", self.w_stall_prob),
        ] {
            if !(0.0..1.0).contains(&p) {
                return Err(bad(field, p, "must be at least 0 and below 1"));
            }
        }
        for (field, prob, max) in [
            ("read_extra_max", self.read_extra_prob, self.read_extra_max),
            (
                "write_extra_max",
                self.write_extra_prob,
                self.write_extra_max,
            ),
        ] {
            if max > 1_000_000 {
                return Err(bad(field, max, "must be at most 1000000"));
            }
            if prob > 0.0 && max == 0 {
                return Err(bad(
                    field,
                    max,
                    "must be at least 1 when its probability is above 0",
                ));
            }
        }
        Ok(())
    }
}
