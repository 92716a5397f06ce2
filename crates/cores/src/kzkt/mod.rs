//! The EKF covariance update `P - K Z K^T` (Piat et al. 2018, section 6.2;
//! `docs/kzkt.md`): `pe`, one processing element (two multipliers, an adder
//! and a subtractor, as the paper's PEs); `interface`, the top's parameters,
//! streams, control ports, `P`'s layout in block RAM and cycle counts;
//! `top`, the array with its loader, sequencer and unload; `axi`, the array
//! behind an AXI4-Lite slave, with its register map.

pub mod axi;
pub mod interface;
pub mod pe;
pub mod top;
