// Shared by both targets: feed the input in pieces whose sizes come from its first bytes.
use hexa_protocol::{Decoder, MAX_TOKEN_LEN};

pub fn check(mut decoder: Decoder, data: &[u8]) {
    let (sizes, body) = data.split_at(data.len().min(4));
    let mut rest = body;
    let mut k = 0;
    let mut emitted = 0u64;
    while !rest.is_empty() {
        let step = usize::from(sizes.get(k % sizes.len().max(1)).copied().unwrap_or(0)) + 1;
        let (piece, tail) = rest.split_at(step.min(rest.len()));
        decoder.feed(piece, |t| {
            emitted += 1;
            if let Ok(tok) = t {
                assert!(tok.id.entry().in_range(tok.value));
            }
        });
        assert!(decoder.pending_len() < MAX_TOKEN_LEN);
        rest = tail;
        k += 1;
    }
    let c = decoder.counters();
    assert_eq!(c.ok + c.dropped(), emitted);
}
