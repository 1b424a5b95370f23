//! Shared fixtures for the integration tests.

pub mod pty;
pub mod scene;
