//! The bottom layer: linear-algebra types, the names of the degrees of freedom and the one error
//! type. Imports nothing else of the crate.

pub mod dof;
pub mod error;
pub mod exact;
pub mod finite;
pub mod mat6;
pub mod math;
pub mod message;
pub mod random;
#[cfg(test)]
pub(crate) mod test_lcg;
