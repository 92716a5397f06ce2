//! Reusable building blocks described with the DSL: AXI4-Stream ports and
//! streams inside a design with the skid buffer, latency-tracked pipelines,
//! pipelined adder trees, counters and state machines with named states.

pub mod adder_tree;
pub mod counter;
pub mod fsm;
pub mod pipe;
pub mod skid;
pub mod stream;
