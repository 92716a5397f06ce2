//! The EKF covariance update `P - K Z K^T` (Piat et al. 2018, section 6.2;
//! `docs/kzkt.md`): `pe`, one processing element of the array (two
//! multipliers, an adder and a subtractor, as the paper's PEs).

pub mod pe;
