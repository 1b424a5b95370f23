//! Decode a capture: one `KC VALUE` line per token, then the counters.
//!
//! ```text
//! cargo run -p hexa-protocol --example decode -- [--uplink] [FILE]
//! ```
//! Reads FILE, or standard input when FILE is absent or `-`. Dropped tokens are
//! reported on standard error so that standard output stays machine-readable.

use std::io::{self, BufWriter, Read, Write};
use std::process::ExitCode;

use hexa_protocol::{Decoder, Link};

const USAGE: &str = "usage: decode [--uplink] [FILE]";

fn main() -> ExitCode {
    let mut link = Link::Downlink;
    let mut path: Option<String> = None;
    for arg in std::env::args().skip(1) {
        match arg.as_str() {
            "--uplink" => link = Link::Uplink,
            "--downlink" => link = Link::Downlink,
            "-h" | "--help" => {
                println!("{USAGE}\nDecode Hexa tokens from FILE or stdin.");
                return ExitCode::SUCCESS;
            }
            a if a.starts_with("--") => {
                eprintln!("decode: unknown option '{a}'\n{USAGE}");
                return ExitCode::from(2);
            }
            a => {
                if path.replace(a.to_owned()).is_some() {
                    eprintln!("decode: more than one FILE\n{USAGE}");
                    return ExitCode::from(2);
                }
            }
        }
    }
    match run(link, path.as_deref()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("decode: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(link: Link, path: Option<&str>) -> io::Result<()> {
    let mut input: Box<dyn Read> = match path {
        None | Some("-") => Box::new(io::stdin().lock()),
        Some(p) => Box::new(
            std::fs::File::open(p).map_err(|e| io::Error::new(e.kind(), format!("{p}: {e}")))?,
        ),
    };
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    let mut decoder = Decoder::new(link);
    let mut buf = vec![0u8; 64 * 1024];
    let mut write_err: Option<io::Error> = None;
    loop {
        let n = match input.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        decoder.feed(&buf[..n], |t| match t {
            Ok(tok) => {
                if write_err.is_none()
                    && let Err(e) = writeln!(out, "{tok}")
                {
                    write_err = Some(e);
                }
            }
            Err(e) => eprintln!("dropped: {e}"),
        });
        if let Some(e) = write_err.take() {
            return Err(e);
        }
    }
    if decoder.pending_len() > 0 {
        eprintln!(
            "dropped: {} bytes of an unfinished token at the end",
            decoder.pending_len()
        );
    }
    writeln!(out, "{}", decoder.counters())?;
    out.flush()
}
