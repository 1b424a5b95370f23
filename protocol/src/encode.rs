//! Encoders into a caller's buffer (SPEC §2).

use crate::decode::MAX_TOKEN_LEN;
use crate::dictionary::{Link, TokenId};

/// Why a token could not be encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    #[error("'{}' is not sent on the {link:?}", .id.entry().name)]
    WrongDirection { id: TokenId, link: Link },
    #[error("value {value} outside the range of '{}'", .id.entry().name)]
    OutOfRange { id: TokenId, value: i32 },
    #[error("buffer of {have} bytes is too small for a {need}-byte token")]
    BufferTooSmall { need: usize, have: usize },
}

/// Encode one token into `buf`, returning its length (at most [`MAX_TOKEN_LEN`]).
///
/// The dictionary decides whether `id` may travel on `link` and whether `value` is in
/// range, so an encoder can never put a token on the wire that the other side's
/// decoder must drop.
pub fn encode(
    link: Link,
    id: TokenId,
    value: i32,
    checksum: bool,
    buf: &mut [u8],
) -> Result<usize, EncodeError> {
    let entry = id.entry();
    if !entry.direction.allows(link) {
        return Err(EncodeError::WrongDirection { id, link });
    }
    if !entry.in_range(value) {
        return Err(EncodeError::OutOfRange { id, value });
    }
    // The length first, so the token is written straight into `buf`: building it in a
    // local array and copying it out cost two `memmove` calls per token (variable
    // lengths), about a third of the encoder's time.
    let downlink = link == Link::Downlink;
    let magnitude = value.unsigned_abs();
    let digits = decimal_len(magnitude);
    let n = usize::from(downlink)
        + 2
        + usize::from(value < 0)
        + digits
        + if checksum { 3 } else { 0 }
        + 1;
    debug_assert!(n <= MAX_TOKEN_LEN);
    let have = buf.len();
    let tok = buf
        .get_mut(..n)
        .ok_or(EncodeError::BufferTooSmall { need: n, have })?;
    let mut at = 0;
    if downlink {
        tok[0] = b'[';
        at = 1;
    }
    let body_start = at;
    tok[at] = entry.kind;
    tok[at + 1] = entry.channel;
    at += 2;
    if value < 0 {
        tok[at] = b'-';
        at += 1;
    }
    write_decimal(magnitude, &mut tok[at..at + digits]);
    at += digits;
    if checksum {
        let sum = tok[body_start..at].iter().fold(0u8, |a, &b| a ^ b);
        tok[at] = b'*';
        tok[at + 1] = HEX_UPPER[usize::from(sum >> 4)];
        tok[at + 2] = HEX_UPPER[usize::from(sum & 0xf)];
        at += 3;
    }
    tok[at] = if downlink { b']' } else { b';' };
    Ok(n)
}

const HEX_UPPER: &[u8; 16] = b"0123456789ABCDEF";

/// "00" … "99": two digits per division halves the divisions of a plain loop.
static PAIRS: [[u8; 2]; 100] = {
    let mut t = [[0u8; 2]; 100];
    let mut i = 0;
    while i < 100 {
        t[i] = [b'0' + (i / 10) as u8, b'0' + (i % 10) as u8];
        i += 1;
    }
    t
};

/// Number of decimal digits of `v` (1 for 0).
fn decimal_len(v: u32) -> usize {
    let mut len = 1;
    let mut bound = 10u64;
    while u64::from(v) >= bound {
        len += 1;
        bound *= 10;
    }
    len
}

/// Decimal digits of `v` into `out`, which is exactly [`decimal_len`]`(v)` bytes long,
/// from the right.
fn write_decimal(mut v: u32, out: &mut [u8]) {
    let mut i = out.len();
    while v >= 100 && i >= 2 {
        let pair = PAIRS[(v % 100) as usize];
        v /= 100;
        i -= 2;
        out[i] = pair[0];
        out[i + 1] = pair[1];
    }
    if v >= 10 && i >= 2 {
        let pair = PAIRS[v as usize];
        out[i - 2] = pair[0];
        out[i - 1] = pair[1];
    } else if i >= 1 {
        out[i - 1] = b'0' + (v % 10) as u8;
    }
}

/// Encodes a sequence of tokens into a fixed buffer, e.g. one telemetry cycle.
#[derive(Debug)]
pub struct Encoder<'a> {
    link: Link,
    checksum: bool,
    buf: &'a mut [u8],
    len: usize,
}

impl<'a> Encoder<'a> {
    pub fn new(link: Link, checksum: bool, buf: &'a mut [u8]) -> Encoder<'a> {
        Encoder {
            link,
            checksum,
            buf,
            len: 0,
        }
    }

    /// Append one token; on error nothing is appended.
    pub fn push(&mut self, id: TokenId, value: i32) -> Result<(), EncodeError> {
        let n = encode(
            self.link,
            id,
            value,
            self.checksum,
            &mut self.buf[self.len..],
        )?;
        self.len += n;
        Ok(())
    }

    pub fn bytes(&self) -> &[u8] {
        &self.buf[..self.len]
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(feature = "std")]
mod io_helpers {
    use super::*;
    extern crate std;
    use std::io;
    use std::vec::Vec;

    /// Write one token to a writer.
    pub fn write_token<W: io::Write>(
        w: &mut W,
        link: Link,
        id: TokenId,
        value: i32,
        checksum: bool,
    ) -> io::Result<usize> {
        let mut buf = [0u8; MAX_TOKEN_LEN];
        let n = encode(link, id, value, checksum, &mut buf)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
        w.write_all(&buf[..n])?;
        Ok(n)
    }

    /// Append one token to a byte vector.
    pub fn push_token(
        out: &mut Vec<u8>,
        link: Link,
        id: TokenId,
        value: i32,
        checksum: bool,
    ) -> Result<usize, EncodeError> {
        let mut buf = [0u8; MAX_TOKEN_LEN];
        let n = encode(link, id, value, checksum, &mut buf)?;
        out.extend_from_slice(&buf[..n]);
        Ok(n)
    }
}

#[cfg(feature = "std")]
pub use io_helpers::{push_token, write_token};
