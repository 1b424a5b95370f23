//! How regularly a recorded session sent its heartbeats (and any other uplink token):
//! count, rate, and the gaps between sends, read off the recording's time stamps.
//!
//! ```sh
//! cargo run -p hexa-gcs --example uplink_timing -- FILE.hexarec [TOKEN]   # TOKEN: Hb (default), Rx, …
//! ```

use std::path::PathBuf;

use anyhow::Context;
use hexa_gcs::recording::{Direction, Recording};
use hexa_protocol::{ChecksumPolicy, Decoder};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(
        args.next()
            .context("usage: uplink_timing FILE.hexarec [TOKEN]")?,
    );
    let token = args.next().unwrap_or_else(|| "Hb".to_owned());
    let rec = Recording::open(&path)?;
    let mut dec = Decoder::uplink().with_policy(ChecksumPolicy::Optional);
    let mut times = Vec::new();
    for r in rec.records.iter().filter(|r| r.dir == Direction::Tx) {
        dec.feed(&r.bytes, |res| {
            if let Ok(t) = res {
                let e = t.id.entry();
                if [e.kind, e.channel] == token.as_bytes() {
                    times.push(r.t);
                }
            }
        });
    }
    anyhow::ensure!(
        times.len() >= 2,
        "fewer than two {token} in {}",
        path.display()
    );
    let mut gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let span = times[times.len() - 1] - times[0];
    gaps.sort_by(f64::total_cmp);
    let pct = |p: f64| gaps[((gaps.len() - 1) as f64 * p).round() as usize];
    println!(
        "{token}: {} sent over {span:.1} s = {:.2} Hz; gap p50 {:.3} s, p99 {:.3} s, max {:.3} s",
        times.len(),
        (times.len() - 1) as f64 / span,
        pct(0.5),
        pct(0.99),
        gaps[gaps.len() - 1],
    );
    Ok(())
}
