//! How the vehicle talks: the serial link's settings, shared by the configuration
//! (`params`), the firmware (decoder policy, checksums, telemetry plan) and the UART.

/// How the vehicle talks (the CLI's `--baud`, `--strict`, `--no-checksum`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinkConfig {
    pub baud: u32,
    /// Reject uplink commands without a checksum (reason 6).
    pub strict: bool,
    /// Send checksums on the downlink.
    pub checksum: bool,
}

impl Default for LinkConfig {
    fn default() -> LinkConfig {
        LinkConfig {
            baud: hexa_protocol::serial::DEFAULT_BAUD,
            strict: false,
            checksum: true,
        }
    }
}
