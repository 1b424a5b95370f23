//! Streaming decoders for both directions (SPEC §2).
//!
//! Feed byte slices of any size; tokens come out through a callback. A token may be
//! split across any number of calls: the decoder keeps at most one partial token
//! (< [`MAX_TOKEN_LEN`] bytes) between calls and never allocates.
//!
//! The hot path parses a token in place from a fixed 24-byte window of the input, so
//! indexing needs no bounds checks; digits are read eight at a time (SWAR) and turned
//! into a number with three multiplications instead of a divide or a per-digit loop.
//! Near the end of a slice the same parser runs on a zero-padded copy: a verdict that
//! depends on a padding byte means "incomplete", so there is one grammar, not two.

use crate::dictionary::Link;
use crate::dictionary::{LOOKUP_DOWNLINK, LOOKUP_UPLINK, RANGES, TokenId, lookup_index};

/// The longest legal token: `[` K C `-2147483648` `*HH` `]`.
pub const MAX_TOKEN_LEN: usize = 18;

/// Parse window: the longest token plus room for an 8-byte load at any digit offset.
const WINDOW: usize = 24;

/// A decoded token that passed grammar, checksum and dictionary checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Token {
    pub id: TokenId,
    /// Wire value, within the dictionary's range.
    pub value: i32,
    /// Whether the token carried a (valid) checksum.
    pub checksummed: bool,
}

impl Token {
    pub fn new(id: TokenId, value: i32) -> Token {
        Token {
            id,
            value,
            checksummed: true,
        }
    }

    /// Physical value through the dictionary's scale.
    pub fn physical(&self) -> f64 {
        self.id.entry().to_physical(self.value)
    }
}

impl core::fmt::Display for Token {
    /// `KC VALUE`, as the decode tool prints it.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let e = self.id.entry();
        write!(f, "{}{} {}", e.kind as char, e.channel as char, self.value)
    }
}

/// Why a token was dropped. Each maps to one counter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, thiserror::Error)]
pub enum DecodeError {
    #[error("syntax error")]
    Syntax,
    #[error("token too long or value outside i32")]
    Overflow,
    #[error("checksum mismatch")]
    Checksum,
    /// The token had no checksum where the [`ChecksumPolicy`] requires one (counted
    /// with `checksum`).
    #[error("checksum missing")]
    MissingChecksum,
    #[error("unknown token '{}{}'", *.kind as char, *.channel as char)]
    Unknown { kind: u8, channel: u8 },
    #[error("value {value} outside the range of '{}'", .id.entry().name)]
    Range { id: TokenId, value: i32 },
}

/// Outcome counters of one decoder; every byte fed ends up in exactly one class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct Counters {
    pub ok: u64,
    pub syntax: u64,
    pub overflow: u64,
    pub checksum: u64,
    pub unknown: u64,
    pub range: u64,
    /// Bytes outside any token (downlink: between tokens; uplink: skipped while
    /// resynchronising, and stray `;`). Whitespace between uplink commands is not noise.
    pub noise: u64,
}

impl Counters {
    /// Tokens dropped for any reason.
    pub fn dropped(&self) -> u64 {
        self.syntax + self.overflow + self.checksum + self.unknown + self.range
    }

    fn count(&mut self, e: &DecodeError) {
        match e {
            DecodeError::Syntax => self.syntax += 1,
            DecodeError::Overflow => self.overflow += 1,
            DecodeError::Checksum | DecodeError::MissingChecksum => self.checksum += 1,
            DecodeError::Unknown { .. } => self.unknown += 1,
            DecodeError::Range { .. } => self.range += 1,
        }
    }
}

impl core::fmt::Display for Counters {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "ok={} syntax={} overflow={} checksum={} unknown={} range={} noise={}",
            self.ok,
            self.syntax,
            self.overflow,
            self.checksum,
            self.unknown,
            self.range,
            self.noise
        )
    }
}

/// Whether tokens without a checksum are accepted.
///
/// The checksum is optional on the wire so that the thesis's strings stay valid, but
/// in a checksummed stream a single corrupted byte can turn `*` into a digit or delete
/// it (`Pr0*12;` → `Pr012;`), leaving a well-formed token *without* checksum and with a
/// wrong value. A receiver that knows its peer checksums must therefore refuse
/// unchecksummed tokens.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ChecksumPolicy {
    /// Accept tokens with or without a checksum (a checksum, when present, must match).
    Optional,
    /// Drop tokens without a checksum ([`DecodeError::MissingChecksum`]).
    Required,
    /// Optional until the first token with a valid checksum, then required until
    /// [`Decoder::reset_stream`]: a peer that checksums once checksums always.
    #[default]
    Auto,
}

/// What the grammar says about the bytes at the start of a window.
enum Verdict {
    /// A well-formed token of `len` bytes whose checksum (if any) matched.
    Token {
        len: usize,
        kind: u8,
        channel: u8,
        value: i32,
        checksummed: bool,
    },
    /// Drop the token: `len` bytes belong to it. When `framed`, they end with the
    /// token's terminator; otherwise resynchronisation starts at the byte after them
    /// (downlink: it may be the `[` that restarts a token).
    Error {
        len: usize,
        error: DecodeError,
        framed: bool,
    },
    /// The verdict depends on bytes not received yet.
    Incomplete,
}

/// A streaming decoder for one direction of the link.
#[derive(Debug, Clone)]
pub struct Decoder {
    link: Link,
    /// The partial token carried between calls, zero-padded to the window.
    pending: [u8; WINDOW],
    pending_len: usize,
    /// Uplink only: dropping bytes up to and including the next `;`.
    skipping: bool,
    policy: ChecksumPolicy,
    /// Checksums are required now (policy `Required`, or `Auto` after a checksummed token).
    require_checksum: bool,
    counters: Counters,
}

impl Decoder {
    pub fn new(link: Link) -> Decoder {
        Decoder {
            link,
            pending: [0; WINDOW],
            pending_len: 0,
            skipping: false,
            policy: ChecksumPolicy::Auto,
            require_checksum: false,
            counters: Counters::default(),
        }
    }

    /// Set the checksum policy (default [`ChecksumPolicy::Auto`]).
    pub fn with_policy(mut self, policy: ChecksumPolicy) -> Decoder {
        self.set_policy(policy);
        self
    }

    pub fn set_policy(&mut self, policy: ChecksumPolicy) {
        self.policy = policy;
        self.require_checksum = policy == ChecksumPolicy::Required;
    }

    pub fn policy(&self) -> ChecksumPolicy {
        self.policy
    }

    /// Whether a token without checksum would be dropped now.
    pub fn requires_checksum(&self) -> bool {
        self.require_checksum
    }

    /// Decoder for what a vehicle sends (`[KCvalue]`).
    pub fn downlink() -> Decoder {
        Decoder::new(Link::Downlink)
    }

    /// Decoder for what a station sends (`KCvalue;`).
    pub fn uplink() -> Decoder {
        Decoder::new(Link::Uplink)
    }

    pub fn link(&self) -> Link {
        self.link
    }

    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// Bytes of a partial token held between calls (always < [`MAX_TOKEN_LEN`]).
    pub fn pending_len(&self) -> usize {
        self.pending_len
    }

    /// Forget any partial token and what `Auto` learned (e.g. after a reconnect);
    /// counters are kept.
    pub fn reset_stream(&mut self) {
        self.pending_len = 0;
        self.pending = [0; WINDOW];
        self.skipping = false;
        self.require_checksum = self.policy == ChecksumPolicy::Required;
    }

    /// Decode `input`, calling `out` for every token or dropped token, in order.
    pub fn feed<F>(&mut self, input: &[u8], mut out: F)
    where
        F: FnMut(Result<Token, DecodeError>),
    {
        match self.link {
            Link::Downlink => self.feed_impl::<false, F>(input, &mut out),
            Link::Uplink => self.feed_impl::<true, F>(input, &mut out),
        }
    }

    fn feed_impl<const UP: bool, F>(&mut self, input: &[u8], out: &mut F)
    where
        F: FnMut(Result<Token, DecodeError>),
    {
        let mut i = 0;
        if self.pending_len > 0 {
            match self.resume::<UP, F>(input, out) {
                Some(used) => i = used,
                None => return,
            }
        }
        while i < input.len() {
            if UP && self.skipping {
                match input[i..].iter().position(|&b| b == b';') {
                    Some(p) => {
                        self.counters.noise += p as u64;
                        self.skipping = false;
                        i += p + 1;
                        continue;
                    }
                    None => {
                        self.counters.noise += (input.len() - i) as u64;
                        return;
                    }
                }
            }
            let b = input[i];
            let start_ok = if UP { is_letter(b) } else { b == b'[' };
            if !start_ok {
                i += self.between_tokens::<UP, F>(&input[i..], out);
                continue;
            }
            if let Some(w) = input
                .get(i..i + WINDOW)
                .and_then(|w| <&[u8; WINDOW]>::try_from(w).ok())
            {
                i += self.judge::<UP, F>(parse::<UP>(w, WINDOW), out);
                continue;
            }
            let rest = &input[i..];
            let mut w = [0u8; WINDOW];
            w[..rest.len()].copy_from_slice(rest);
            let verdict = parse::<UP>(&w, rest.len());
            if let Verdict::Incomplete = verdict {
                self.pending = w;
                self.pending_len = rest.len();
                return;
            }
            i += self.judge::<UP, F>(verdict, out);
        }
    }

    /// Bytes before a token start. Returns how many were consumed (≥ 1).
    #[cold]
    fn between_tokens<const UP: bool, F>(&mut self, rest: &[u8], out: &mut F) -> usize
    where
        F: FnMut(Result<Token, DecodeError>),
    {
        if UP {
            match rest[0] {
                b' ' | b'\t' | b'\r' | b'\n' => {}
                b';' => self.counters.noise += 1, // an empty command
                _ => {
                    // A command must start with a letter: drop it through the next `;`.
                    self.counters.syntax += 1;
                    out(Err(DecodeError::Syntax));
                    self.skipping = true;
                    return 0;
                }
            }
            1
        } else {
            let n = rest.iter().position(|&b| b == b'[').unwrap_or(rest.len());
            self.counters.noise += n as u64;
            n
        }
    }

    /// Continue the partial token with new input. Returns the input bytes used, or
    /// `None` when all of it went into a still-partial token.
    fn resume<const UP: bool, F>(&mut self, input: &[u8], out: &mut F) -> Option<usize>
    where
        F: FnMut(Result<Token, DecodeError>),
    {
        let held = self.pending_len;
        let take = input.len().min(WINDOW - held);
        self.pending[held..held + take].copy_from_slice(&input[..take]);
        let verdict = parse::<UP>(&self.pending, held + take);
        if let Verdict::Incomplete = verdict {
            self.pending_len = held + take;
            return None;
        }
        self.pending_len = 0;
        let len = self.judge::<UP, F>(verdict, out);
        // The grammar decided nothing on the held bytes alone, so the token reaches into
        // the new input; `saturating_sub` only guards that reasoning.
        self.pending = [0; WINDOW];
        Some(len.saturating_sub(held))
    }

    /// Apply the dictionary to a grammar verdict, count and emit it. Returns its length.
    #[inline(always)]
    fn judge<const UP: bool, F>(&mut self, verdict: Verdict, out: &mut F) -> usize
    where
        F: FnMut(Result<Token, DecodeError>),
    {
        match verdict {
            Verdict::Token {
                len,
                kind,
                channel,
                value,
                checksummed,
            } => {
                let result = if checksummed {
                    if self.policy == ChecksumPolicy::Auto {
                        self.require_checksum = true;
                    }
                    check_dictionary::<UP>(kind, channel, value, true)
                } else if self.require_checksum {
                    Err(DecodeError::MissingChecksum)
                } else {
                    check_dictionary::<UP>(kind, channel, value, false)
                };
                match &result {
                    Ok(_) => self.counters.ok += 1,
                    Err(e) => self.counters.count(e),
                }
                out(result);
                len
            }
            Verdict::Error { len, error, framed } => {
                self.counters.count(&error);
                out(Err(error));
                if UP && !framed {
                    self.skipping = true;
                }
                len
            }
            Verdict::Incomplete => 0,
        }
    }
}

#[inline(always)]
fn check_dictionary<const UP: bool>(
    kind: u8,
    channel: u8,
    value: i32,
    checksummed: bool,
) -> Result<Token, DecodeError> {
    let table = if UP { &LOOKUP_UPLINK } else { &LOOKUP_DOWNLINK };
    // The grammar admits only ASCII letters and digits here, so the index exists; a
    // token missing from this direction's table is unknown on this link.
    let idx = lookup_index(kind, channel)
        .and_then(|i| table.get(i))
        .copied();
    let found = idx.and_then(|i| Some((TokenId::ALL.get(i as usize)?, RANGES.get(i as usize)?)));
    match found {
        Some((&id, &(min, max))) => {
            if value >= min && value <= max {
                Ok(Token {
                    id,
                    value,
                    checksummed,
                })
            } else {
                Err(DecodeError::Range { id, value })
            }
        }
        None => Err(DecodeError::Unknown { kind, channel }),
    }
}

#[inline(always)]
fn is_letter(b: u8) -> bool {
    (b | 0x20).wrapping_sub(b'a') < 26
}

#[inline(always)]
fn is_digit(b: u8) -> bool {
    b.wrapping_sub(b'0') < 10
}

/// Hex digit values (either case); 0xff for every other byte.
static HEX: [u8; 256] = {
    let mut t = [0xffu8; 256];
    let mut i = 0;
    while i < 10 {
        t[b'0' as usize + i] = i as u8;
        i += 1;
    }
    let mut i = 0;
    while i < 6 {
        t[b'A' as usize + i] = 10 + i as u8;
        t[b'a' as usize + i] = 10 + i as u8;
        i += 1;
    }
    t
};

#[inline(always)]
fn hex_value(b: u8) -> Option<u8> {
    let v = HEX[usize::from(b)];
    if v == 0xff { None } else { Some(v) }
}

const ONES: u64 = 0x0101_0101_0101_0101;

/// Number of leading ASCII digits in the 8 bytes of `x` (little-endian), 0..=8.
#[inline(always)]
fn leading_digits(x: u64) -> usize {
    let t = x ^ (ONES * 0x30);
    // Bit 7 of a byte of `u` is set when the byte's low 7 bits of `t` are ≥ 10; the mask
    // keeps additions inside their byte. Bit 7 of `t` itself catches bytes ≥ 0x80.
    let u = (t & (ONES * 0x7f)).wrapping_add(ONES * 0x76);
    let non_digit = (u | t) & (ONES * 0x80);
    (non_digit.trailing_zeros() / 8) as usize
}

/// Value of the first `n` (1..=8) digits of `x`, the first byte most significant.
#[inline(always)]
fn digits_value(x: u64, n: usize) -> u64 {
    let t = (x ^ (ONES * 0x30)) << (8 * (8 - n)); // leading zero digits fill the low bytes
    // Combine neighbours pairwise: bytes → 2-digit lanes → 4-digit lanes → 8 digits.
    let t = ((t & 0x000f_000f_000f_000f) * 10) + ((t >> 8) & 0x000f_000f_000f_000f);
    let t = ((t & 0x0000_00ff_0000_00ff) * 100) + ((t >> 16) & 0x0000_00ff_0000_00ff);
    ((t & 0x0000_0000_0000_ffff) * 10_000) + ((t >> 32) & 0x0000_0000_0000_ffff)
}

/// XOR of the first `n` (0..=8) bytes of `x`.
#[inline(always)]
fn xor_bytes(x: u64, n: usize) -> u8 {
    let m = if n >= 8 {
        x
    } else {
        x & ((1u64 << (8 * n)) - 1)
    };
    let m = m ^ (m >> 32);
    let m = m ^ (m >> 16);
    (m ^ (m >> 8)) as u8
}

/// Parse the token at the start of `w`; bytes at `avail` and beyond are padding.
///
/// Downlink windows start at `[`, uplink windows at the KIND letter.
#[inline(always)]
fn parse<const UP: bool>(w: &[u8; WINDOW], avail: usize) -> Verdict {
    let base = if UP { 0 } else { 1 };
    let end_byte = if UP { b';' } else { b']' };
    // An error decided by the byte at `at`: incomplete if that byte has not arrived.
    let fail = |at: usize, error: DecodeError| -> Verdict {
        if at >= avail {
            Verdict::Incomplete
        } else {
            Verdict::Error {
                len: at,
                error,
                framed: false,
            }
        }
    };

    let kind = w[base];
    if !is_letter(kind) {
        return fail(base, DecodeError::Syntax);
    }
    let channel = w[base + 1];
    if !(is_letter(channel) || is_digit(channel)) {
        return fail(base + 1, DecodeError::Syntax);
    }
    let mut sum = kind ^ channel;
    let mut j = base + 2;
    let negative = w[j] == b'-';
    if negative {
        sum ^= b'-';
        j += 1;
    }

    let mut chunk = [0u8; 8];
    chunk.copy_from_slice(&w[j..j + 8]);
    let x = u64::from_le_bytes(chunk);
    let n = leading_digits(x);
    if n == 0 {
        return fail(j, DecodeError::Syntax);
    }
    let mut magnitude = digits_value(x, n);
    sum ^= xor_bytes(x, n);
    let mut p = j + n;
    if n == 8 {
        // Nine and ten digit values are rare: finish them a byte at a time.
        while p < j + 10 && is_digit(w[p]) {
            magnitude = magnitude * 10 + u64::from(w[p] - b'0');
            sum ^= w[p];
            p += 1;
        }
        if is_digit(w[p]) {
            return fail(p, DecodeError::Overflow);
        }
    }
    if p >= avail {
        return Verdict::Incomplete; // more digits may follow
    }
    let limit = if negative {
        1u64 << 31
    } else {
        (1u64 << 31) - 1
    };
    if magnitude > limit {
        return Verdict::Error {
            len: p,
            error: DecodeError::Overflow,
            framed: false,
        };
    }
    let value = if negative {
        (magnitude as i64).wrapping_neg() as i32
    } else {
        magnitude as i32
    };

    let b = w[p];
    if b == end_byte {
        return Verdict::Token {
            len: p + 1,
            kind,
            channel,
            value,
            checksummed: false,
        };
    }
    if b != b'*' {
        return fail(p, DecodeError::Syntax);
    }
    let Some(hi) = hex_value(w[p + 1]) else {
        return fail(p + 1, DecodeError::Syntax);
    };
    let Some(lo) = hex_value(w[p + 2]) else {
        return fail(p + 2, DecodeError::Syntax);
    };
    if w[p + 3] != end_byte {
        return fail(p + 3, DecodeError::Syntax);
    }
    if p + 3 >= avail {
        return Verdict::Incomplete;
    }
    if (hi << 4 | lo) != sum {
        return Verdict::Error {
            len: p + 4,
            error: DecodeError::Checksum,
            framed: true,
        };
    }
    Verdict::Token {
        len: p + 4,
        kind,
        channel,
        value,
        checksummed: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swar_digit_helpers_match_scalar() {
        for s in ["7", "12", "305", "99999999", "1234567x", "0000", "9;"] {
            let mut b = [0u8; 8];
            b[..s.len()].copy_from_slice(s.as_bytes());
            let x = u64::from_le_bytes(b);
            let n = s.bytes().take_while(u8::is_ascii_digit).count();
            assert_eq!(leading_digits(x), n, "{s}");
            let expect: u64 = s[..n].parse().unwrap();
            assert_eq!(digits_value(x, n), expect, "{s}");
            let xor = s.bytes().take(n).fold(0, |a, b| a ^ b);
            assert_eq!(xor_bytes(x, n), xor, "{s}");
        }
    }

    #[test]
    fn non_ascii_bytes_are_not_digits() {
        for b in [0x00u8, 0x2f, 0x3a, 0x80, 0xb0, 0xb9, 0xff] {
            let x = u64::from(b);
            assert_eq!(leading_digits(x), 0, "{b:#x}");
        }
    }
}
