//! Reusable building blocks described with the DSL: AXI4-Stream ports,
//! latency-tracked pipelines, pipelined adder trees, counters and state
//! machines with named states.

pub mod adder_tree;
pub mod counter;
pub mod fsm;
pub mod pipe;
pub mod stream;
