//! Recordings: every session, both directions, raw bytes with time stamps.
//!
//! File format (little-endian), append-only:
//!
//! ```text
//! "HEXAREC1\n"                                   magic
//! record*: dir u8 (0 rx, 1 tx) | t f64 (s) | len u32 | bytes[len] | crc32 u32
//! ```
//!
//! The CRC covers dir, t, len and the bytes. A reader stops at the first record that
//! is cut short or fails its CRC and reports it: every complete record before it is
//! returned. The writer flushes at least every 100 ms, so a `kill -9` loses at most
//! the last 0.1 s (the operating system keeps what was written).

use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub const MAGIC: &[u8; 9] = b"HEXAREC1\n";
/// Bytes of a record around its payload.
const OVERHEAD: usize = 1 + 8 + 4 + 4;
/// Longest payload a reader accepts (a bigger length means a damaged record).
const MAX_RECORD: u32 = 1 << 20;
/// The writer never holds unflushed data for longer than this.
pub const FLUSH_EVERY: Duration = Duration::from_millis(100);

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    /// Vehicle → station.
    Rx,
    /// Station → vehicle.
    Tx,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub dir: Direction,
    pub t: f64,
    pub bytes: Vec<u8>,
}

#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The message carries the cause itself (not as `source`), so a chain printed with
    /// `{:#}` says it once.
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: io::Error },
    #[error("{}: not a Hexa recording (bad magic)", path.display())]
    NotARecording { path: PathBuf },
}

/// Appends records to a file; writing errors are logged once and then ignored, so a
/// full disk never takes the link down.
pub struct Recorder {
    out: BufWriter<File>,
    path: PathBuf,
    last_flush: Instant,
    failed: bool,
    pub records: u64,
}

impl Recorder {
    pub fn create(path: &Path) -> Result<Recorder, RecordingError> {
        let io_err = |error| RecordingError::Io {
            path: path.to_owned(),
            error,
        };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io_err)?;
        }
        let file = OpenOptions::new()
            .create_new(true)
            .append(true)
            .open(path)
            .map_err(io_err)?;
        let mut out = BufWriter::with_capacity(64 * 1024, file);
        out.write_all(MAGIC)
            .and_then(|_| out.flush())
            .map_err(io_err)?;
        Ok(Recorder {
            out,
            path: path.to_owned(),
            last_flush: Instant::now(),
            failed: false,
            records: 0,
        })
    }

    /// A new recording named by the date and time in `dir`.
    pub fn in_dir(dir: &Path) -> Result<Recorder, RecordingError> {
        let stamp = chrono::Local::now().format("%Y-%m-%d_%H-%M-%S%.3f");
        Recorder::create(&dir.join(format!("hexa-{stamp}.hexarec")))
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn write(&mut self, dir: Direction, t: f64, bytes: &[u8]) {
        if self.failed || bytes.is_empty() {
            return;
        }
        let mut head = [0u8; 13];
        head[0] = match dir {
            Direction::Rx => 0,
            Direction::Tx => 1,
        };
        head[1..9].copy_from_slice(&t.to_le_bytes());
        head[9..13].copy_from_slice(&(bytes.len() as u32).to_le_bytes());
        let mut crc = crc32fast::Hasher::new();
        crc.update(&head);
        crc.update(bytes);
        let result = self
            .out
            .write_all(&head)
            .and_then(|_| self.out.write_all(bytes))
            .and_then(|_| self.out.write_all(&crc.finalize().to_le_bytes()));
        self.records += 1;
        if let Err(e) = result {
            self.fail(e);
        }
        self.flush_if_due();
    }

    pub fn flush_if_due(&mut self) {
        if !self.failed && self.last_flush.elapsed() >= FLUSH_EVERY {
            if let Err(e) = self.out.flush() {
                self.fail(e);
            }
            self.last_flush = Instant::now();
        }
    }

    pub fn finish(&mut self) {
        if !self.failed
            && let Err(e) = self.out.flush()
        {
            self.fail(e);
        }
    }

    fn fail(&mut self, e: io::Error) {
        log::error!("recording {} stopped: {e}", self.path.display());
        self.failed = true;
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        self.finish();
    }
}

/// What a reader found after the last good record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Tail {
    /// The file ends exactly after a record.
    Clean,
    /// The last `bytes` bytes are a record cut short (a crash while writing).
    Truncated { bytes: usize },
    /// A record at `offset` fails its check; the rest of the file is skipped.
    Damaged { offset: usize },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub records: Vec<Record>,
    pub tail: Tail,
}

impl Recording {
    /// Parse a whole recording held in memory.
    pub fn parse(data: &[u8]) -> Option<Recording> {
        let body = data.strip_prefix(MAGIC.as_slice())?;
        let mut records = Vec::new();
        let mut at = 0usize;
        let tail = loop {
            let rest = &body[at..];
            if rest.is_empty() {
                break Tail::Clean;
            }
            if rest.len() < OVERHEAD {
                break Tail::Truncated { bytes: rest.len() };
            }
            let dir = match rest[0] {
                0 => Direction::Rx,
                1 => Direction::Tx,
                _ => {
                    break Tail::Damaged {
                        offset: MAGIC.len() + at,
                    };
                }
            };
            let t = f64::from_le_bytes(rest[1..9].try_into().unwrap_or([0; 8]));
            let len = u32::from_le_bytes(rest[9..13].try_into().unwrap_or([0; 4]));
            if len > MAX_RECORD || !t.is_finite() {
                break Tail::Damaged {
                    offset: MAGIC.len() + at,
                };
            }
            let total = OVERHEAD + len as usize;
            if rest.len() < total {
                break Tail::Truncated { bytes: rest.len() };
            }
            let payload = &rest[13..13 + len as usize];
            let stored =
                u32::from_le_bytes(rest[13 + len as usize..total].try_into().unwrap_or([0; 4]));
            let mut crc = crc32fast::Hasher::new();
            crc.update(&rest[..13]);
            crc.update(payload);
            if crc.finalize() != stored {
                break Tail::Damaged {
                    offset: MAGIC.len() + at,
                };
            }
            records.push(Record {
                dir,
                t,
                bytes: payload.to_vec(),
            });
            at += total;
        };
        Some(Recording { records, tail })
    }

    pub fn open(path: &Path) -> Result<Recording, RecordingError> {
        let mut data = Vec::new();
        File::open(path)
            .and_then(|mut f| f.read_to_end(&mut data))
            .map_err(|error| RecordingError::Io {
                path: path.to_owned(),
                error,
            })?;
        let rec = Recording::parse(&data).ok_or_else(|| RecordingError::NotARecording {
            path: path.to_owned(),
        })?;
        match rec.tail {
            Tail::Clean => {}
            Tail::Truncated { bytes } => {
                log::warn!(
                    "{}: the last {bytes} bytes are an unfinished record; skipped",
                    path.display()
                )
            }
            Tail::Damaged { offset } => {
                log::warn!(
                    "{}: damaged record at byte {offset}; the rest is skipped",
                    path.display()
                )
            }
        }
        Ok(rec)
    }

    /// Duration from the first to the last record, s.
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((self.records.first()?.t, self.records.last()?.t))
    }
}

/// Where recordings go: `$HEXA_GCS_DATA_DIR`, or the platform's data directory
/// (Linux: `~/.local/share/hexa-gcs/recordings`).
pub fn default_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("HEXA_GCS_DATA_DIR") {
        return PathBuf::from(d).join("recordings");
    }
    directories::ProjectDirs::from("", "", "hexa-gcs")
        .map(|p| p.data_dir().join("recordings"))
        .unwrap_or_else(|| PathBuf::from("hexa-gcs-recordings"))
}
