//! `Counters`: what the model counts over a run (all in the result JSON).
//!
//! * per port: bursts, beats and bytes read and written (bytes = beats x
//!   D / 8, strobes not considered), the slots the port's bursts used,
//!   `idle_cycles` (cycles with no handshake on any of the port's five
//!   channels), and the read latency from each AR handshake to its first R
//!   beat handshake (sum and maximum);
//! * in total: `cycles` (`clock` calls), `slots_used` (blocks served),
//!   `slots_idle` (slots with nothing to serve: `cycles x slots_per_cycle -
//!   slots_used`), and `max_queue` (the longest the request queue was at the
//!   end of a cycle).

use serde::{Deserialize, Serialize};

/// Counters of one port.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PortCounters {
    pub read_bursts: u64,
    pub read_beats: u64,
    pub read_bytes: u64,
    pub write_bursts: u64,
    pub write_beats: u64,
    pub write_bytes: u64,
    pub read_slots: u64,
    pub write_slots: u64,
    pub idle_cycles: u64,
    pub read_latency_sum: u64,
    pub read_latency_max: u64,
}

/// Counters of a run.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counters {
    pub cycles: u64,
    pub slots_used: u64,
    pub slots_idle: u64,
    pub max_queue: u64,
    pub ports: Vec<PortCounters>,
}
