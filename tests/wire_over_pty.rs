//! The wire format survives a real pseudo-terminal in raw mode, both ways, in pieces of
//! whatever size the tty layer delivers. The foundation for the loopback suite.

use std::fs::File;
use std::io::{Read, Write};
use std::os::fd::AsFd;
use std::time::{Duration, Instant};

use hexa_protocol::{Decoder, Link, TokenId, push_token};
use nix::pty::openpty;
use nix::sys::termios::{self, SetArg};

fn raw_pair() -> (File, File) {
    let pty = openpty(None, None).expect("openpty");
    for fd in [pty.master.as_fd(), pty.slave.as_fd()] {
        let mut t = termios::tcgetattr(fd).expect("tcgetattr");
        termios::cfmakeraw(&mut t);
        termios::tcsetattr(fd, SetArg::TCSANOW, &t).expect("tcsetattr");
    }
    (File::from(pty.master), File::from(pty.slave))
}

fn pump(link: Link, tokens: &[(TokenId, i32)], writer: &mut File, reader: &mut File) -> Decoder {
    let mut bytes = Vec::new();
    for &(id, v) in tokens {
        push_token(&mut bytes, link, id, v, true).expect("in range");
    }
    let expected = bytes.len();
    std::thread::scope(|s| {
        let h = s.spawn(|| {
            // Small writes, as a paced serial writer would make them.
            for chunk in bytes.chunks(7) {
                writer.write_all(chunk).expect("write pty");
            }
            writer.flush().expect("flush");
        });
        let mut dec = Decoder::new(link);
        let mut got = Vec::new();
        let mut buf = [0u8; 256];
        let mut read = 0;
        let deadline = Instant::now() + Duration::from_secs(10);
        while read < expected && Instant::now() < deadline {
            let n = reader.read(&mut buf).expect("read pty");
            read += n;
            dec.feed(&buf[..n], |t| got.push(t));
        }
        h.join().expect("writer thread");
        let pairs: Vec<(TokenId, i32)> = got
            .into_iter()
            .map(|t| t.map(|t| (t.id, t.value)).expect("valid token"))
            .collect();
        assert_eq!(pairs, tokens);
        dec
    })
}

#[test]
fn downlink_and_uplink_cross_a_raw_pty_intact() {
    let (mut master, mut slave) = raw_pair();
    let down: Vec<(TokenId, i32)> = (0..2000)
        .map(|i| {
            let id = TokenId::on(Link::Downlink)
                .nth(i % 40)
                .expect("40 downlink tokens or more");
            let e = id.entry();
            (id, e.min + (i as i32 * 7919) % (e.max - e.min).max(1))
        })
        .collect();
    let dec = pump(Link::Downlink, &down, &mut slave, &mut master);
    assert_eq!(dec.counters().ok, 2000);
    assert_eq!(dec.counters().dropped() + dec.counters().noise, 0);

    let up = vec![
        (TokenId::Heartbeat, 1),
        (TokenId::TakeOff, 1),
        (TokenId::ManualRoll, -2500),
        (TokenId::Kill, 1),
    ];
    let dec = pump(Link::Uplink, &up, &mut master, &mut slave);
    assert_eq!(dec.counters().ok, 4);
}
