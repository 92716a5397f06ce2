//! The request/response form of memory access that blocks use inside a
//! design: five [`Stream`]s, simpler than AXI4, turned into an AXI4 master
//! by [`crate::blocks::axi_adapter`].
//!
//! For a [`MemConfig`] of `A` address bits, `D` data bits and `k` length
//! bits:
//!
//! | stream | direction | fields | flags |
//! | --- | --- | --- | --- |
//! | read request | block → memory | `addr: u(A)`, `len: u(k)` | none |
//! | read data | memory → block | `data: u(D)`, `resp: u(2)` | `last` |
//! | write request | block → memory | `addr: u(A)`, `len: u(k)` | none |
//! | write data | block → memory | `data: u(D)`, `strb: u(D/8)` | none |
//! | write response | memory → block | `error: u(1)` | none |
//!
//! * A request asks for `len + 1` beats (1 ..= 2^k; `len` is coded as AXI's
//!   `AxLEN`, so that every value of the field is a valid request) of `D/8`
//!   bytes each, at consecutive word addresses from `addr`, a byte address.
//!   `addr` should be aligned to `D/8` bytes; its low `log2(D/8)` bits are
//!   ignored (the access starts at the word holding `addr`). Addresses wrap
//!   at `2^A`.
//! * Read data: exactly `len + 1` beats per read request, in request order;
//!   `resp` is the slave's RRESP of that beat (0 = OKAY, 2 = SLVERR, 3 =
//!   DECERR); `last` is 1 on the request's final beat only.
//! * Write data: exactly `len + 1` beats per write request, in request order;
//!   `strb` has one bit per byte of `data` (bit i enables byte i, bits
//!   `8i ..= 8i+7`). The form has no `last`: the beats are counted against
//!   the requests.
//! * Write response: one beat per write request, in request order, once
//!   every beat of it is written; `error` is 1 if any part of the request
//!   got a BRESP other than OKAY.
//! * Reads and writes are independent: nothing orders a read after a write
//!   (as in AXI4); a block that needs to read what it wrote waits for the
//!   write response first.
//!
//! The streams follow the [`Stream`] rules: a raised valid holds its beat
//! until it transfers.

use crate::blocks::stream::{Field, Stream};
use crate::ty::Ty;

/// The widths of the request/response form.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemConfig {
    /// Bits of a byte address (12 ..= 64 when used with AXI4).
    pub addr_width: u32,
    /// Bits of a data beat (32, 64 or 128 when used with AXI4).
    pub data_width: u32,
    /// `k`: bits of a request's `len` (beats - 1), 1 ..= 24; a request has
    /// at most `2^k` beats.
    pub len_bits: u32,
}

impl Default for MemConfig {
    /// 32-bit addresses, 64-bit data, requests of up to 256 beats.
    fn default() -> MemConfig {
        MemConfig { addr_width: 32, data_width: 64, len_bits: 8 }
    }
}

impl MemConfig {
    /// Bytes per beat, `D / 8`.
    pub fn bytes(&self) -> u32 {
        self.data_width / 8
    }
    /// The reason the configuration is not allowed, if it is not.
    pub fn check(&self) -> Result<(), String> {
        if !(1..=24).contains(&self.len_bits) {
            return Err(format!("request length bits {} not in 1..=24", self.len_bits));
        }
        if self.data_width < 8 || !self.data_width.is_power_of_two() {
            return Err(format!("data width {} is not a power of two of at least 8", self.data_width));
        }
        Ok(())
    }
}

/// Fields of a read or write request: `addr: u(A)`, `len: u(k)`.
pub fn req_fields(cfg: &MemConfig) -> Vec<Field> {
    vec![Field::new("addr", Ty::u(cfg.addr_width)), Field::new("len", Ty::u(cfg.len_bits))]
}

/// Fields of read data (which has `last`): `data: u(D)`, `resp: u(2)`.
pub fn read_data_fields(cfg: &MemConfig) -> Vec<Field> {
    vec![Field::new("data", Ty::u(cfg.data_width)), Field::new("resp", Ty::u(2))]
}

/// Fields of write data: `data: u(D)`, `strb: u(D/8)`.
pub fn write_data_fields(cfg: &MemConfig) -> Vec<Field> {
    vec![Field::new("data", Ty::u(cfg.data_width)), Field::new("strb", Ty::u(cfg.bytes()))]
}

/// Fields of a write response: `error: u(1)`.
pub fn write_resp_fields() -> Vec<Field> {
    vec![Field::new("error", Ty::bit())]
}

/// What a block sends to memory.
#[derive(Debug)]
pub struct MemRequests {
    /// Read requests ([`req_fields`]).
    pub read_req: Stream,
    /// Write requests ([`req_fields`]).
    pub write_req: Stream,
    /// Write data ([`write_data_fields`]).
    pub write_data: Stream,
}

/// What memory sends back to a block.
#[derive(Debug)]
pub struct MemResponses {
    /// Read data ([`read_data_fields`], `last` on a request's final beat).
    pub read_data: Stream,
    /// Write responses ([`write_resp_fields`]), one per write request.
    pub write_resp: Stream,
}
