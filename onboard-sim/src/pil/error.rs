//! Why the flight controller in QEMU could not be started, or stopped answering.

use std::path::PathBuf;
use std::time::Duration;

use hexa_firmware::pil;

use super::Board;
use crate::clock::Micros;

/// Why the flight controller in QEMU could not be started or stopped answering.
#[derive(Debug, thiserror::Error)]
pub enum PilError {
    #[error(
        "no flight-controller image at {0}: build it with `cargo build -p hexa-fc --target \
         thumbv7em-none-eabihf --profile fc` (and `rustup target add thumbv7em-none-eabihf`), \
         or name one with --image"
    )]
    NoImage(PathBuf),
    // The cause follows in the error's chain (`hexa-sim` prints it after a colon).
    #[error("cannot start {qemu} (install it: `sudo apt-get install qemu-system-arm`)")]
    Spawn {
        qemu: String,
        source: std::io::Error,
    },
    #[error("the emulator's pipes")]
    Io(#[from] std::io::Error),
    #[error("no answer from the flight controller to tick {tick} within {after:?}{}{}", stopped_after(*.partial), mcu_said(.said))]
    Timeout {
        /// The exchange (counted from 0) that went unanswered.
        tick: u64,
        after: Duration,
        said: String,
        /// Bytes of a frame that had arrived when the wait ended (0: none).
        partial: usize,
    },
    #[error("{image} did not boot on QEMU's {machine} ({how}): is it the image for this board? (`--board {board}` flies `{}`){}", .board.image_name(), mcu_said(.said))]
    NoBoot {
        image: PathBuf,
        board: Board,
        machine: &'static str,
        /// "no boot message within 20s", "the emulator exited".
        how: String,
        said: String,
    },
    #[error("the image was built for another board (code {got}), not `--board {expected}`")]
    WrongBoard { got: u8, expected: Board },
    #[error("the emulator exited{}", mcu_said(.said))]
    Exited { said: String },
    #[error("the flight controller stopped at tick {tick}{}", mcu_said(.said))]
    Crashed { tick: u64, said: String },
    #[error("the flight controller is at {mcu:?}, the plant at {host:?}: the two clocks parted")]
    Desync { mcu: Micros, host: Micros },
    #[error("the exchange with the flight controller broke at tick {tick}: {what}")]
    Damaged { tick: u64, what: String },
    #[error("PIL carries a ground link up to {max} baud, not {0}", max = pil::MAX_BAUD)]
    Baud(u32),
    #[error("the flight controller speaks protocol {got}, this host {expected}")]
    Version { got: u8, expected: u8 },
    #[error("the flight controller refused message {tag:?} (code {code})")]
    Refused { tag: char, code: u8 },
    #[error("unexpected answer from the flight controller: {0}")]
    Unexpected(String),
    #[error("a message did not fit the protocol")]
    Wire(#[from] pil::WireError),
}

/// What the MCU printed outside frames (a panic or fault message), for an error.
fn mcu_said(text: &str) -> String {
    if text.is_empty() {
        String::new()
    } else {
        format!("; it said: {text}")
    }
}

fn stopped_after(partial: usize) -> String {
    if partial == 0 {
        String::new()
    } else {
        format!(" (a frame stopped after {partial} bytes: truncated)")
    }
}
