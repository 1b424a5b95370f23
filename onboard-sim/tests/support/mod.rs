//! Shared fixtures for the integration tests.

pub mod people;
pub mod pty;
pub mod scene;
