//! Board support: one module per board, each implementing [`crate::board::Board`].

pub mod f405;
pub mod mps2;
