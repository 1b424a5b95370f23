//! The boards `hexa-fc` is built for, and how QEMU emulates each.

use std::path::{Path, PathBuf};

use hexa_firmware::pil;

/// The flight-controller boards `hexa-fc` is built for, and the QEMU machine of each
/// (`hexa-sim pil --board`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Board {
    /// QEMU's `mps2-an386` (Cortex-M4 FPGA image), the image `hexa-fc`.
    #[default]
    Mps2,
    /// An STM32F405 (QEMU's `netduinoplus2`), the image `hexa-fc-f405`.
    F405,
}

impl Board {
    /// The `-M` QEMU emulates it with.
    pub fn machine(self) -> &'static str {
        match self {
            Board::Mps2 => "mps2-an386",
            Board::F405 => "netduinoplus2",
        }
    }

    /// The bin of `hexa-fc` built for it.
    pub fn image_name(self) -> &'static str {
        match self {
            Board::Mps2 => "hexa-fc",
            Board::F405 => "hexa-fc-f405",
        }
    }

    /// `hexa_firmware::pil::board`'s code, as the image's boot message gives it.
    pub fn code(self) -> u8 {
        match self {
            Board::Mps2 => pil::board::MPS2_AN386,
            Board::F405 => pil::board::STM32F405,
        }
    }

    pub(super) fn of_code(code: u8) -> Option<Board> {
        [Board::Mps2, Board::F405]
            .into_iter()
            .find(|b| b.code() == code)
    }

    /// Where `cargo build -p hexa-fc --target thumbv7em-none-eabihf --profile fc` puts
    /// its image in this workspace (`CARGO_TARGET_DIR` honoured, a relative one taken
    /// from the workspace root, where the build runs).
    pub fn default_image(self) -> PathBuf {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let target = std::env::var_os("CARGO_TARGET_DIR")
            .map_or_else(|| root.join("target"), |t| root.join(t));
        target
            .join("thumbv7em-none-eabihf/fc")
            .join(self.image_name())
    }
}

impl std::fmt::Display for Board {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Board::Mps2 => "mps2",
            Board::F405 => "f405",
        })
    }
}
