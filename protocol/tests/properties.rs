//! Property tests: round trip, corruption, arbitrary bytes.

mod common;

use common::{decode_split, decode_split_with, encode_all, ok_pairs};
use hexa_protocol::{ChecksumPolicy, DICTIONARY, Decoder, Link, MAX_TOKEN_LEN, TokenId};
use proptest::prelude::*;

/// Any dictionary token that may travel on `link`, with any in-range value.
fn token_on(link: Link) -> impl Strategy<Value = (TokenId, i32)> {
    let ids: Vec<TokenId> = TokenId::on(link).collect();
    proptest::sample::select(ids).prop_flat_map(|id| {
        let e = id.entry();
        // Bias towards the edges of the range, where off-by-ones live.
        prop_oneof![Just(e.min), Just(e.max), e.min..=e.max,].prop_map(move |v| (id, v))
    })
}

fn link() -> impl Strategy<Value = Link> {
    prop_oneof![Just(Link::Downlink), Just(Link::Uplink)]
}

#[derive(Debug, Clone)]
enum Mutation {
    /// XOR the byte at the offset with a non-zero mask.
    Flip(usize, u8),
    Insert(usize, u8),
    Delete(usize),
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn round_trip_any_split(
        (link, tokens) in link().prop_flat_map(|l| (Just(l), proptest::collection::vec(token_on(l), 0..60))),
        checksum in any::<bool>(),
        cuts in proptest::collection::vec(any::<usize>(), 0..20),
    ) {
        let bytes = encode_all(link, &tokens, checksum);
        let (out, c, pending) = decode_split(link, &bytes, &cuts);
        prop_assert_eq!(ok_pairs(&out), tokens.clone());
        prop_assert!(out.iter().all(|t| t.as_ref().map(|t| t.checksummed == checksum).unwrap_or(false)));
        prop_assert_eq!(c.ok as usize, tokens.len());
        prop_assert_eq!(c.dropped() + c.noise, 0);
        prop_assert!(pending < MAX_TOKEN_LEN);
    }

    /// The encoder's bytes are the SPEC §2 text spelled out with `format!`, and a buffer
    /// one byte short is refused without being written.
    #[test]
    fn encode_matches_the_spelled_out_grammar(
        (link, (id, value)) in link().prop_flat_map(|l| (Just(l), token_on(l))),
        checksum in any::<bool>(),
    ) {
        let e = id.entry();
        let body = format!("{}{}{}", e.kind as char, e.channel as char, value);
        let sum = body.bytes().fold(0u8, |a, b| a ^ b);
        let tail = if checksum { format!("*{sum:02X}") } else { String::new() };
        let want = match link {
            Link::Downlink => format!("[{body}{tail}]"),
            Link::Uplink => format!("{body}{tail};"),
        };
        let mut buf = [0u8; MAX_TOKEN_LEN];
        let n = hexa_protocol::encode(link, id, value, checksum, &mut buf)
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(&buf[..n], want.as_bytes());
        let mut short = vec![0xAAu8; n - 1];
        prop_assert!(hexa_protocol::encode(link, id, value, checksum, &mut short).is_err());
        prop_assert!(short.iter().all(|&b| b == 0xAA));
    }

    /// At most one corruption per token (what an 8-bit XOR can promise): no token comes
    /// out with a value or id that was not sent at that place, every untouched token
    /// survives, and every lost token is accounted for by a counter.
    #[test]
    fn corruption_never_yields_a_wrong_value(
        (link, tokens) in link().prop_flat_map(|l| (Just(l), proptest::collection::vec(token_on(l), 1..40))),
        hits in proptest::collection::vec((any::<prop::sample::Index>(), any::<prop::sample::Index>(), 0u8..3, 1u8..=255), 1..12),
        cuts in proptest::collection::vec(any::<usize>(), 0..10),
    ) {
        let encoded: Vec<Vec<u8>> = tokens.iter().map(|t| encode_all(link, &[*t], true)).collect();
        let mut mutated = vec![None; tokens.len()];
        for (tok, off, kind, byte) in &hits {
            let t = tok.index(tokens.len());
            if mutated[t].is_some() { continue; }
            let len = encoded[t].len();
            mutated[t] = Some(match kind {
                0 => Mutation::Flip(off.index(len), *byte),
                1 => Mutation::Insert(off.index(len + 1), *byte),
                _ => Mutation::Delete(off.index(len)),
            });
        }
        let mut bytes = Vec::new();
        for (t, enc) in encoded.iter().enumerate() {
            let mut e = enc.clone();
            match mutated[t] {
                Some(Mutation::Flip(i, m)) => e[i] ^= m,
                Some(Mutation::Insert(i, b)) => e.insert(i, b),
                Some(Mutation::Delete(i)) => { e.remove(i); }
                None => {}
            }
            bytes.extend_from_slice(&e);
        }
        // The receiver of a checksummed stream requires checksums (see ChecksumPolicy).
        let decoder = Decoder::new(link).with_policy(ChecksumPolicy::Required);
        let (out, c, pending) = decode_split_with(decoder, &bytes, &cuts);
        let got = ok_pairs(&out);
        // `got` is a subsequence of what was sent: nothing invented, nothing altered.
        prop_assert!(is_subsequence(&got, &tokens), "decoded {:?} from {:?}", got, bytes);
        // Every token that no corruption touched is in `got`. On the uplink a command
        // whose `;` was destroyed runs into the next one, and resynchronisation (after
        // the next `;`) takes that one too.
        let must_survive: Vec<(TokenId, i32)> = tokens
            .iter()
            .enumerate()
            .filter(|&(t, _)| {
                mutated[t].is_none() && !(link == Link::Uplink && t > 0 && mutated[t - 1].is_some())
            })
            .map(|(_, tok)| *tok)
            .collect();
        prop_assert!(is_subsequence(&must_survive, &got), "lost an untouched token: {:?}", bytes);
        let lost = (tokens.len() - got.len()) as u64;
        // A token cut at the very end of the stream is still held, waiting for its end.
        let held = u64::from(pending > 0);
        prop_assert!(lost <= c.dropped() + c.noise + held, "lost {lost} but counters {c}");
        prop_assert_eq!(c.ok as usize, got.len());
        prop_assert!(pending < MAX_TOKEN_LEN);
    }

    #[test]
    fn arbitrary_bytes_never_panic_and_state_stays_bounded(
        link in link(),
        bytes in proptest::collection::vec(any::<u8>(), 0..400),
        cuts in proptest::collection::vec(any::<usize>(), 0..40),
    ) {
        let (out, c, pending) = decode_split(link, &bytes, &cuts);
        prop_assert!(pending < MAX_TOKEN_LEN);
        prop_assert_eq!(c.ok + c.dropped(), out.len() as u64);
        for t in out.iter().flatten() {
            prop_assert!(t.id.entry().in_range(t.value));
        }
    }

    /// Bytes that look almost like tokens reach the deep branches of the grammar.
    #[test]
    fn token_like_noise_never_panics(
        link in link(),
        bytes in proptest::collection::vec(prop::sample::select(b"[];*-0123456789gxMbAaFf \n".to_vec()), 0..300),
        cuts in proptest::collection::vec(any::<usize>(), 0..40),
    ) {
        let (out, _, pending) = decode_split(link, &bytes, &cuts);
        prop_assert!(pending < MAX_TOKEN_LEN);
        for t in out.iter().flatten() {
            prop_assert!(t.id.entry().in_range(t.value));
        }
    }

    #[test]
    fn physical_round_trip(id in proptest::sample::select(TokenId::ALL.to_vec()), frac in 0.0f64..=1.0) {
        let e = id.entry();
        let wire = e.min as f64 + (e.max as f64 - e.min as f64) * frac;
        let wire = wire.round() as i32;
        prop_assert_eq!(e.from_physical(e.to_physical(wire)), Some(wire));
        prop_assert_eq!(e.from_physical_clamped(e.to_physical(wire)), wire);
    }
}

fn is_subsequence<T: PartialEq>(needle: &[T], hay: &[T]) -> bool {
    let mut it = hay.iter();
    needle.iter().all(|n| it.any(|h| h == n))
}

#[test]
fn physical_conversion_edges() {
    let e = TokenId::EstRoll.entry();
    assert_eq!(e.from_physical(12.5), Some(1250));
    assert_eq!(e.from_physical(-0.005), Some(-1)); // half away from zero
    assert_eq!(e.from_physical(181.0), None);
    assert_eq!(e.from_physical(f64::NAN), None);
    assert_eq!(e.from_physical_clamped(f64::INFINITY), 18000);
    assert_eq!(e.from_physical_clamped(f64::NAN), 0);
    assert!((e.to_physical(-1250) + 12.5).abs() < 1e-12);
}

#[test]
fn dictionary_is_consistent() {
    use std::collections::HashSet;
    let mut names = HashSet::new();
    for (i, e) in DICTIONARY.iter().enumerate() {
        assert_eq!(e.id as usize, i);
        assert!(names.insert(e.name), "duplicate name {}", e.name);
        assert!(e.kind.is_ascii_alphabetic() && e.channel.is_ascii_alphanumeric());
        assert!(e.scale > 0.0);
        assert_eq!(TokenId::from_letters(e.kind, e.channel), Some(e.id));
        assert!(
            e.name
                .bytes()
                .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_')
        );
    }
    for term in [
        hexa_protocol::GainTerm::P,
        hexa_protocol::GainTerm::I,
        hexa_protocol::GainTerm::D,
    ] {
        for axis in hexa_protocol::LoopAxis::ALL {
            let id = TokenId::gain(term, axis);
            assert_eq!(id.entry().channel, axis.letter());
        }
    }
    assert_eq!(TokenId::from_letters(b'z', b'z'), None);
    assert_eq!(TokenId::motor(0), Some(TokenId::Motor1));
    assert_eq!(TokenId::motor(5), Some(TokenId::Motor6));
    assert_eq!(TokenId::cell(3), Some(TokenId::Cell4));
    assert_eq!((TokenId::motor(6), TokenId::cell(6)), (None, None));
    assert_eq!(TokenId::from_letters(0xff, b'x'), None);
}
