//! Shared fixtures for the integration tests.

pub mod fc_image;
pub mod people;
pub mod probe;
pub mod pty;
pub mod scene;
