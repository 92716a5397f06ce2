//! The protocol rules the model checks on every cycle, and `Violation`.
//!
//! The master's outputs are checked each cycle, port by port (lowest first),
//! channel by channel in the order AR, AW, W; the first broken rule fails the
//! run. Rules 1 and 2 are checked every cycle on AR, AW and W; rules 3 to 8
//! on each AR and AW handshake; rule 9 on each W handshake (and on an AW
//! handshake that meets W beats that came ahead of it); rule 10 by the VPI
//! tasks only (four-state values).
//!
//! | # | rule | what breaks it |
//! | --- | --- | --- |
//! | R1 | `valid-held` | VALID was high and READY low in the previous cycle, and VALID is low now |
//! | R2 | `payload-stable` | VALID was high and READY low in the previous cycle, and the payload changed (AR/AW: addr, len, size, burst, cache, prot; W: data, strb, last) |
//! | R3 | `size` | `arsize`/`awsize` is not `log2(D / 8)` (only full-width beats) |
//! | R4 | `burst-type` | `arburst`/`awburst` is not INCR (`2'b01`) |
//! | R5 | `burst-length` | `arlen + 1`/`awlen + 1` is above `max_burst` (16) |
//! | R6 | `aligned` | the address is not a multiple of D / 8 |
//! | R7 | `4k-boundary` | the burst crosses a 4 KB boundary |
//! | R8 | `in-memory` | a byte of the burst lies outside the memory image |
//! | R9 | `wlast` | WLAST low on the burst's last beat, or high on another beat (the burst's length is its AW's; W beats ahead of their AW are checked against `max_burst` until the AW comes, then against its length) |
//! | R10 | `unknown-value` | (VPI) X or Z on a VALID or READY, or on WLAST or a payload bit of a channel whose VALID is high |
//!
//! W data may come before its AW (AXI4 allows it): W beats are taken, in
//! order, into the oldest burst that has not had all its beats; an AW takes
//! the oldest burst that has no AW yet. At most `max_outstanding_writes`
//! W bursts may be ahead of their AW (`wready` is low while a new one would
//! exceed it). A burst joins the queue when it has both its AW and its last
//! W beat.
//!
//! The violation's `cycle` is the cycle of the handshake or sample that
//! breaks the rule (for R9 found at a later AW, the cycle of that AW).

use std::fmt;

use crate::signals::Channel;

/// A numbered protocol rule (module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rule {
    ValidHeld,
    PayloadStable,
    Size,
    BurstType,
    BurstLength,
    Aligned,
    Boundary4k,
    InMemory,
    WLast,
    UnknownValue,
}

impl Rule {
    /// All rules, in number order.
    pub const ALL: [Rule; 10] = [
        Rule::ValidHeld,
        Rule::PayloadStable,
        Rule::Size,
        Rule::BurstType,
        Rule::BurstLength,
        Rule::Aligned,
        Rule::Boundary4k,
        Rule::InMemory,
        Rule::WLast,
        Rule::UnknownValue,
    ];

    /// The rule's number: R1 is 1.
    pub fn number(self) -> u32 {
        Rule::ALL.iter().position(|&r| r == self).unwrap() as u32 + 1
    }

    /// The rule's name, e.g. `valid-held`.
    pub fn name(self) -> &'static str {
        match self {
            Rule::ValidHeld => "valid-held",
            Rule::PayloadStable => "payload-stable",
            Rule::Size => "size",
            Rule::BurstType => "burst-type",
            Rule::BurstLength => "burst-length",
            Rule::Aligned => "aligned",
            Rule::Boundary4k => "4k-boundary",
            Rule::InMemory => "in-memory",
            Rule::WLast => "wlast",
            Rule::UnknownValue => "unknown-value",
        }
    }

    /// The rule with this name, if any.
    pub fn from_name(name: &str) -> Option<Rule> {
        Rule::ALL.into_iter().find(|r| r.name() == name)
    }
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "R{} {}", self.number(), self.name())
    }
}

/// A broken protocol rule: it fails the run.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Violation {
    /// The cycle (count of `clock` calls before it, from 0).
    pub cycle: u64,
    pub port: usize,
    pub channel: Channel,
    pub rule: Rule,
    /// What was seen, with the values.
    pub detail: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "AXI protocol violation at cycle {}, port {}, channel {}: rule {}: {}",
            self.cycle, self.port, self.channel, self.rule, self.detail
        )
    }
}

impl std::error::Error for Violation {}

/// An AR or AW request as the rules see it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct AddrReq {
    pub addr: u64,
    pub len: u8,
    pub size: u8,
    pub burst: u8,
    pub cache: u8,
    pub prot: u8,
}

/// What rules 3 to 8 need to know.
pub(crate) struct Limits {
    pub axsize: u8,
    pub data_bytes: u64,
    pub max_burst: u32,
    pub mem_base: u64,
    pub mem_end: u64,
}

/// Rules 3 to 8 on one AR/AW handshake: the rule and its detail, if broken.
pub(crate) fn check_request(prefix: &str, r: &AddrReq, l: &Limits) -> Option<(Rule, String)> {
    if r.size != l.axsize {
        return Some((
            Rule::Size,
            format!(
                "{prefix}size = {} but the data width needs {}",
                r.size, l.axsize
            ),
        ));
    }
    if r.burst != 1 {
        return Some((
            Rule::BurstType,
            format!("{prefix}burst = {} but only INCR (1) is served", r.burst),
        ));
    }
    let beats = u64::from(r.len) + 1;
    if beats > u64::from(l.max_burst) {
        return Some((
            Rule::BurstLength,
            format!(
                "{prefix}len = {} ({beats} beats), above max_burst = {}",
                r.len, l.max_burst
            ),
        ));
    }
    if r.addr & (l.data_bytes - 1) != 0 {
        return Some((
            Rule::Aligned,
            format!(
                "{prefix}addr = {:#x} is not a multiple of {}",
                r.addr, l.data_bytes
            ),
        ));
    }
    let bytes = beats * l.data_bytes;
    let last = r.addr.checked_add(bytes - 1);
    let crosses = match last {
        Some(e) => e >> 12 != r.addr >> 12,
        None => true,
    };
    if crosses {
        return Some((
            Rule::Boundary4k,
            format!(
                "{prefix}addr = {:#x} with {beats} beats of {} bytes crosses a 4 KB boundary",
                r.addr, l.data_bytes
            ),
        ));
    }
    if r.addr < l.mem_base || last.unwrap() >= l.mem_end {
        return Some((
            Rule::InMemory,
            format!(
                "{prefix}addr = {:#x}..{:#x} is not inside the memory {:#x}..{:#x}",
                r.addr,
                r.addr + bytes,
                l.mem_base,
                l.mem_end
            ),
        ));
    }
    None
}

/// Rules 1 and 2 on one channel: `prev` is the previous cycle's
/// (valid, payload) with the ready the model drove then.
pub(crate) fn check_hold<P: PartialEq + fmt::Debug>(
    name: &str,
    prev_valid: bool,
    prev_ready: bool,
    prev: &P,
    valid: bool,
    now: &P,
) -> Option<(Rule, String)> {
    if !prev_valid || prev_ready {
        return None;
    }
    if !valid {
        return Some((
            Rule::ValidHeld,
            format!("{name}valid fell while {name}ready was low in the previous cycle"),
        ));
    }
    if prev != now {
        return Some((
            Rule::PayloadStable,
            format!(
                "the {name} payload changed while {name}ready was low: was {prev:?}, now {now:?}"
            ),
        ));
    }
    None
}
