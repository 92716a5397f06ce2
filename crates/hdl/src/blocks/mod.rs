//! Reusable building blocks described with the DSL: AXI4-Stream ports and
//! streams inside a design with the blocks on them (skid buffer, pipeline
//! stage, FIFO, round-robin arbiter, fork, join), the double buffer
//! (ping-pong) of frames, the AXI4 master bundle,
//! the request/response form of memory access and the adapter between
//! them, latency-tracked pipelines,
//! pipelined adder trees, population counts, counters and state machines with named states,
//! the binary32 floating-point units, register maps and the AXI4-Lite
//! slave that serves them.

pub mod adder_tree;
pub mod arbiter;
pub mod axi;
pub mod axi_lite;
pub mod axi_adapter;
pub mod counter;
pub mod fifo;
pub mod fork;
pub mod fp32_add;
pub mod fp32_mul;
pub mod fsm;
pub mod join;
pub mod mem_req;
pub mod pingpong;
pub mod pipe;
pub mod popcount;
pub mod regmap;
pub mod skid;
pub mod stage;
pub mod stream;
