//! Reusable building blocks described with the DSL: AXI4-Stream ports,
//! latency-tracked pipelines and pipelined adder trees.

pub mod adder_tree;
pub mod pipe;
pub mod stream;
