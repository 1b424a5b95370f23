// Shared helpers for the protocol's integration tests.
#![allow(dead_code)]

use hexa_protocol::{Counters, DecodeError, Decoder, Link, Token, TokenId, push_token};

/// Decode `bytes` fed in pieces that end at `cuts` (sorted or not, any values).
pub fn decode_split(
    link: Link,
    bytes: &[u8],
    cuts: &[usize],
) -> (Vec<Result<Token, DecodeError>>, Counters, usize) {
    decode_split_with(Decoder::new(link), bytes, cuts)
}

pub fn decode_split_with(
    mut dec: Decoder,
    bytes: &[u8],
    cuts: &[usize],
) -> (Vec<Result<Token, DecodeError>>, Counters, usize) {
    let mut points: Vec<usize> = cuts.iter().map(|c| c % (bytes.len() + 1)).collect();
    points.push(bytes.len());
    points.sort_unstable();
    let mut out = Vec::new();
    let mut start = 0;
    let mut max_pending = 0;
    for p in points {
        dec.feed(&bytes[start..p], |t| out.push(t));
        max_pending = max_pending.max(dec.pending_len());
        start = p;
    }
    (out, *dec.counters(), max_pending)
}

pub fn encode_all(link: Link, tokens: &[(TokenId, i32)], checksum: bool) -> Vec<u8> {
    let mut v = Vec::new();
    for &(id, value) in tokens {
        push_token(&mut v, link, id, value, checksum).expect("in-range token encodes");
    }
    v
}

pub fn ok_pairs(out: &[Result<Token, DecodeError>]) -> Vec<(TokenId, i32)> {
    out.iter()
        .filter_map(|r| r.as_ref().ok())
        .map(|t| (t.id, t.value))
        .collect()
}
