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
    let mut tok = [0u8; MAX_TOKEN_LEN];
    let mut n = 0;
    if link == Link::Downlink {
        tok[0] = b'[';
        n = 1;
    }
    let body_start = n;
    tok[n] = entry.kind;
    tok[n + 1] = entry.channel;
    n += 2;
    if value < 0 {
        tok[n] = b'-';
        n += 1;
    }
    n += write_decimal(value.unsigned_abs(), &mut tok[n..]);
    if checksum {
        let sum = tok[body_start..n].iter().fold(0u8, |a, &b| a ^ b);
        tok[n] = b'*';
        tok[n + 1] = HEX_UPPER[usize::from(sum >> 4)];
        tok[n + 2] = HEX_UPPER[usize::from(sum & 0xf)];
        n += 3;
    }
    tok[n] = if link == Link::Downlink { b']' } else { b';' };
    n += 1;
    let have = buf.len();
    let dst = buf
        .get_mut(..n)
        .ok_or(EncodeError::BufferTooSmall { need: n, have })?;
    dst.copy_from_slice(&tok[..n]);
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

/// Decimal digits of `v` into the start of `out` (which holds ≥ 10 bytes).
fn write_decimal(mut v: u32, out: &mut [u8]) -> usize {
    let mut digits = [0u8; 10];
    let mut i = digits.len();
    while v >= 100 {
        let pair = PAIRS[(v % 100) as usize];
        v /= 100;
        i -= 2;
        digits[i] = pair[0];
        digits[i + 1] = pair[1];
    }
    if v >= 10 {
        let pair = PAIRS[v as usize];
        i -= 2;
        digits[i] = pair[0];
        digits[i + 1] = pair[1];
    } else {
        i -= 1;
        digits[i] = b'0' + v as u8;
    }
    let len = digits.len() - i;
    out[..len].copy_from_slice(&digits[i..]);
    len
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
