//! MAVLink 2 message signing (SPEC §10, `--mavlink-signing-key FILE`): the `mavlink`
//! crate's signatures, timestamps and replay check; here only the key, the decision
//! per message and its reason, so that each drop is counted.
//!
//! The key is the SHA-256 of the file's first line, as MAVProxy's `signing setup` and
//! QGroundControl derive it from a passphrase. With a key everything sent is signed,
//! and a message from a client is taken only with a valid signature whose timestamp is
//! newer than the last one seen on its stream (link, system, component): a replayed
//! frame, a stale one (a new stream more than a minute behind) and a forged one are
//! dropped, as is every unsigned or MAVLink 1 frame.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use mavlink::{MAVLinkMessageRaw, SigningConfig, SigningData};
use sha2::{Digest, Sha256};

/// The link id our signatures carry.
pub const LINK_ID: u8 = 0;

#[derive(Debug, thiserror::Error)]
pub enum SigningKeyError {
    #[error("--mavlink-signing-key {}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("--mavlink-signing-key {}: the first line is empty (it is the passphrase)", path.display())]
    Empty { path: PathBuf },
}

/// The 32-byte key: SHA-256 of the file's first line (without its line end).
pub fn key_from_file(path: &Path) -> Result<[u8; 32], SigningKeyError> {
    let text = std::fs::read_to_string(path).map_err(|source| SigningKeyError::Read {
        path: path.to_owned(),
        source,
    })?;
    let line = text.lines().next().unwrap_or("");
    if line.is_empty() {
        return Err(SigningKeyError::Empty {
            path: path.to_owned(),
        });
    }
    Ok(key_from_passphrase(line))
}

/// SHA-256 of a passphrase, as MAVProxy's `signing setup PASSPHRASE` computes it.
pub fn key_from_passphrase(passphrase: &str) -> [u8; 32] {
    Sha256::digest(passphrase.as_bytes()).into()
}

/// Signing state for one bridge: signs everything out, admits only signed messages.
pub fn signing_data(key: [u8; 32]) -> Arc<SigningData> {
    Arc::new(SigningData::from_config(SigningConfig::new(
        key, LINK_ID, true, false,
    )))
}

/// What becomes of one message from a client.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Admission {
    Admitted,
    /// No signature (or MAVLink 1, which cannot carry one).
    Unsigned,
    /// A signature that is wrong, or right but not newer than the stream's last.
    BadSignature,
}

/// Whether `raw` is taken, given the bridge's signing (`None`: no key, all are).
pub fn admit(raw: &MAVLinkMessageRaw, signing: Option<&SigningData>) -> Admission {
    let Some(signing) = signing else {
        return Admission::Admitted;
    };
    match raw {
        MAVLinkMessageRaw::V1(_) => Admission::Unsigned,
        MAVLinkMessageRaw::V2(v2) => {
            if v2.incompatibility_flags() & mavlink::consts::v2::IFLAG_SIGNED == 0 {
                Admission::Unsigned
            } else if signing.verify_signature(v2) {
                Admission::Admitted
            } else {
                Admission::BadSignature
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_key_is_the_sha256_of_the_first_line() {
        // echo -n hexa | sha256sum
        let want = "054939044e71d671d55e549c97ba458d0bd62db0aa51eb907d7bdd7a981b54f1";
        let got: String = key_from_passphrase("hexa")
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        assert_eq!(got, want);
        let dir = std::env::temp_dir().join(format!("hexa-key-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let file = dir.join("key");
        std::fs::write(&file, "hexa\nsecond line ignored\n").expect("write");
        assert_eq!(
            key_from_file(&file).expect("key"),
            key_from_passphrase("hexa")
        );
        std::fs::write(&file, "\n").expect("write");
        assert!(matches!(
            key_from_file(&file),
            Err(SigningKeyError::Empty { .. })
        ));
        let missing = key_from_file(&dir.join("none")).expect_err("missing");
        assert!(missing.to_string().contains("--mavlink-signing-key"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
