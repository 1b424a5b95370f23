//! Decoder behaviour: the thesis's strings, resynchronisation, error classes.

mod common;

use common::{decode_split, ok_pairs};
use hexa_protocol::{DecodeError, Decoder, Link, TokenId};

#[test]
fn thesis_downlink_string_decodes_byte_exactly() {
    let (out, c, _) = decode_split(Link::Downlink, b"[gx1][gy10][gz8][M11200][M21200]", &[]);
    assert_eq!(
        ok_pairs(&out),
        vec![
            (TokenId::GyroX, 1),
            (TokenId::GyroY, 10),
            (TokenId::GyroZ, 8),
            (TokenId::Motor1, 1200),
            (TokenId::Motor2, 1200),
        ]
    );
    assert_eq!(c.ok, 5);
    assert_eq!(c.dropped() + c.noise, 0);
    assert!(out.iter().all(|t| !t.unwrap().checksummed));
}

#[test]
fn thesis_uplink_string_decodes() {
    let (out, c, _) = decode_split(Link::Uplink, b"M11200;", &[]);
    assert_eq!(ok_pairs(&out), vec![(TokenId::Motor1, 1200)]);
    assert_eq!(c.ok, 1);
}

#[test]
fn spec_examples_with_checksums() {
    let (out, c, _) = decode_split(Link::Downlink, b"[ex-1250*36]", &[]);
    assert_eq!(ok_pairs(&out), vec![(TokenId::EstRoll, -1250)]);
    assert!(out[0].unwrap().checksummed);
    let (out, _, _) = decode_split(Link::Uplink, b"Ct1*06;", &[]);
    assert_eq!(ok_pairs(&out), vec![(TokenId::TakeOff, 1)]);
    // Hex digits are accepted in either case.
    let (out2, _, _) = decode_split(Link::Downlink, b"[ex-1250*36][gx30*1c][gx30*1C]", &[]);
    assert_eq!(ok_pairs(&out2).len(), 3);
    assert_eq!(c.ok, 1);
}

#[test]
fn every_split_of_a_token_decodes_the_same() {
    let mut v = Vec::new();
    hexa_protocol::push_token(&mut v, Link::Downlink, TokenId::GyroZ, -20000, true).unwrap();
    hexa_protocol::push_token(&mut v, Link::Downlink, TokenId::Clock, i32::MAX, true).unwrap();
    assert_eq!(v.len(), "[gz-20000*HH]".len() + "[tm2147483647*HH]".len());
    for a in 0..=v.len() {
        for b in a..=v.len() {
            let (out, c, pending) = decode_split(Link::Downlink, &v, &[a, b]);
            assert_eq!(
                ok_pairs(&out),
                vec![(TokenId::GyroZ, -20000), (TokenId::Clock, i32::MAX)]
            );
            assert_eq!(c.ok, 2);
            assert!(pending < hexa_protocol::MAX_TOKEN_LEN);
        }
    }
}

/// Fed a byte at a time, a stream decodes exactly as it does in one piece: noise
/// skipped and counted, a checksummed token accepted, and (`Auto` policy) every later
/// token without a checksum refused.
#[test]
fn one_byte_at_a_time() {
    // `*04` is the XOR of `gy-7`: the checksum is right, so `Auto` locks on it.
    let stream = b"noise[gx30][gy-7*04]\n[kh99]";
    let mut dec = Decoder::downlink();
    let mut got = Vec::new();
    for b in stream {
        dec.feed(std::slice::from_ref(b), |t| got.push(t));
    }
    let (whole, whole_counters, _) = decode_split(Link::Downlink, stream, &[]);
    assert_eq!(got, whole, "byte at a time decodes as one piece");
    assert_eq!(dec.counters(), &whole_counters);
    assert_eq!(
        ok_pairs(&got),
        vec![(TokenId::GyroX, 30), (TokenId::GyroY, -7)]
    );
    assert!(got[1].is_ok_and(|t| t.checksummed));
    assert_eq!(
        got[2],
        Err(DecodeError::MissingChecksum),
        "[kh99] after a checksum"
    );
    assert_eq!(got.len(), 3);
    assert_eq!(dec.counters().noise, 6, "'noise' and the newline");
    assert!(dec.requires_checksum());
}

#[test]
fn bracket_inside_a_token_restarts_it() {
    let (out, c, _) = decode_split(Link::Downlink, b"[gx3[gy5]", &[]);
    assert_eq!(out[0], Err(DecodeError::Syntax));
    assert_eq!(ok_pairs(&out), vec![(TokenId::GyroY, 5)]);
    assert_eq!((c.syntax, c.ok, c.noise), (1, 1, 0));
}

#[test]
fn unknown_and_range_are_not_syntax() {
    let (out, c, _) = decode_split(Link::Downlink, b"[zz1][vd2][gx20001][Hb3]", &[]);
    assert_eq!(
        out[0],
        Err(DecodeError::Unknown {
            kind: b'z',
            channel: b'z'
        })
    );
    assert_eq!(
        out[1],
        Err(DecodeError::Range {
            id: TokenId::VisionDetected,
            value: 2
        })
    );
    assert_eq!(
        out[2],
        Err(DecodeError::Range {
            id: TokenId::GyroX,
            value: 20001
        })
    );
    // An uplink-only token on the downlink is unknown there.
    assert_eq!(
        out[3],
        Err(DecodeError::Unknown {
            kind: b'H',
            channel: b'b'
        })
    );
    assert_eq!((c.unknown, c.range, c.syntax), (2, 2, 0));

    let (out, c, _) = decode_split(Link::Uplink, b"Zq1; Rx2501; gx5;", &[]);
    assert!(matches!(out[0], Err(DecodeError::Unknown { .. })));
    assert!(matches!(
        out[1],
        Err(DecodeError::Range {
            id: TokenId::ManualRoll,
            value: 2501
        })
    ));
    assert!(matches!(out[2], Err(DecodeError::Unknown { .. })));
    assert_eq!((c.unknown, c.range, c.syntax), (2, 1, 0));
}

#[test]
fn overflow_is_its_own_class() {
    let (out, c, _) = decode_split(
        Link::Downlink,
        b"[tm2147483648][tm12345678901][ex-2147483649][tm2147483647]",
        &[],
    );
    assert_eq!(c.overflow, 3);
    assert_eq!(ok_pairs(&out), vec![(TokenId::Clock, i32::MAX)]);
    // i32::MIN parses (and is then out of the dictionary's range for ex).
    let (out, c, _) = decode_split(Link::Downlink, b"[ex-2147483648]", &[]);
    assert_eq!(
        out[0],
        Err(DecodeError::Range {
            id: TokenId::EstRoll,
            value: i32::MIN
        })
    );
    assert_eq!(c.overflow, 0);
}

#[test]
fn checksum_mismatch_is_counted_and_dropped() {
    let (out, c, _) = decode_split(Link::Downlink, b"[gx30*00][gx30]", &[]);
    assert_eq!(out[0], Err(DecodeError::Checksum));
    assert_eq!(ok_pairs(&out), vec![(TokenId::GyroX, 30)]);
    assert_eq!((c.checksum, c.ok), (1, 1));
    // On the uplink a bad checksum does not swallow the next command.
    let (out, c, _) = decode_split(Link::Uplink, b"Ct1*00;Kk1;", &[]);
    assert_eq!(out[0], Err(DecodeError::Checksum));
    assert_eq!(ok_pairs(&out), vec![(TokenId::Kill, 1)]);
    assert_eq!(c.noise, 0);
}

#[test]
fn uplink_whitespace_and_resync_after_semicolon() {
    let (out, c, _) = decode_split(Link::Uplink, b"  Hb1;\r\n\tCt1;M1 1200;Kk1;\n", &[]);
    assert_eq!(
        ok_pairs(&out),
        vec![
            (TokenId::Heartbeat, 1),
            (TokenId::TakeOff, 1),
            (TokenId::Kill, 1)
        ]
    );
    assert_eq!(c.syntax, 1); // the space inside `M1 1200`
    assert_eq!(c.noise, 5); // " 1200": from the offending space up to its `;`
}

#[test]
fn uplink_garbage_and_overlong_lines() {
    let (out, c, _) = decode_split(Link::Uplink, b"#$%!;M111111111111111111111111;;Hb7;", &[]);
    assert_eq!(ok_pairs(&out), vec![(TokenId::Heartbeat, 7)]);
    assert_eq!(c.syntax, 1);
    assert_eq!(c.overflow, 1);
}

#[test]
fn a_missing_terminator_loses_only_that_token() {
    let (out, c, _) = decode_split(Link::Downlink, b"[gx30[gy40]", &[]);
    assert_eq!(ok_pairs(&out), vec![(TokenId::GyroY, 40)]);
    assert_eq!(c.syntax, 1);
}

#[test]
fn reset_stream_drops_a_partial_token() {
    let mut dec = Decoder::downlink();
    let mut got = Vec::new();
    dec.feed(b"[gx3", |t| got.push(t));
    assert_eq!(dec.pending_len(), 4);
    dec.reset_stream();
    dec.feed(b"0][gy1]", |t| got.push(t));
    assert_eq!(ok_pairs(&got), vec![(TokenId::GyroY, 1)]);
}

#[test]
fn checksum_policy_auto_locks_after_the_first_checksummed_token() {
    use hexa_protocol::ChecksumPolicy;
    let mut dec = Decoder::downlink();
    assert_eq!(dec.policy(), ChecksumPolicy::Auto);
    let mut got = Vec::new();
    dec.feed(b"[gx30]", |t| got.push(t));
    assert!(!dec.requires_checksum());
    dec.feed(b"[gx30*1C][gx31]", |t| got.push(t));
    assert!(dec.requires_checksum());
    assert_eq!(got[2], Err(DecodeError::MissingChecksum));
    assert_eq!(dec.counters().checksum, 1);
    dec.reset_stream();
    dec.feed(b"[gx31]", |t| got.push(t));
    assert_eq!(ok_pairs(&got).len(), 3);

    let mut strict = Decoder::uplink().with_policy(ChecksumPolicy::Required);
    let mut out = Vec::new();
    strict.feed(b"M11200;", |t| out.push(t));
    assert_eq!(out, vec![Err(DecodeError::MissingChecksum)]);
    let mut lax = Decoder::uplink().with_policy(ChecksumPolicy::Optional);
    lax.feed(b"Ct1*06;M11200;", |t| out.push(t));
    assert_eq!(
        ok_pairs(&out),
        vec![(TokenId::TakeOff, 1), (TokenId::Motor1, 1200)]
    );
}

#[test]
fn loop_codes_of_the_step_running_token_round_trip_and_fit_its_range() {
    let e = hexa_protocol::TokenId::StepRunning.entry();
    for axis in hexa_protocol::LoopAxis::ALL {
        let code = axis.code();
        assert!(code > e.min && code <= e.max, "{axis:?}");
        assert_eq!(hexa_protocol::LoopAxis::from_code(code), Some(axis));
    }
    for bad in [0, -1, 7, i32::MIN, i32::MAX] {
        assert_eq!(hexa_protocol::LoopAxis::from_code(bad), None, "{bad}");
    }
}
