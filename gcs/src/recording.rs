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

/// A recording read into memory: for tests and small files. The station's replay and
/// `export` stream a file through a [`RecordReader`] instead, so hours of telemetry cost
/// what their views keep, not the file's size (issue 33).
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    pub records: Vec<Record>,
    pub tail: Tail,
}

impl Recording {
    /// Parse a whole recording held in memory; `None` without the magic.
    pub fn parse(data: &[u8]) -> Option<Recording> {
        let mut reader = RecordReader::new(data).ok()?;
        let mut records = Vec::new();
        // Reading from memory cannot fail; an error would end the records like a cut.
        while let Ok(Some(r)) = reader.next_record() {
            records.push(r.clone());
        }
        let tail = reader.tail().cloned().unwrap_or(Tail::Clean);
        Some(Recording { records, tail })
    }

    pub fn open(path: &Path) -> Result<Recording, RecordingError> {
        let mut reader = RecordReader::open(path)?;
        let mut records = Vec::new();
        while let Some(r) = reader.next_record_at(path)? {
            records.push(r.clone());
        }
        reader.warn_tail(path);
        Ok(Recording {
            records,
            tail: reader.tail().cloned().unwrap_or(Tail::Clean),
        })
    }

    /// Duration from the first to the last record, s.
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((self.records.first()?.t, self.records.last()?.t))
    }
}

/// Anything records can be read from one after the other: a file being streamed
/// ([`RecordReader`]) or records in memory (`recording.records.iter()`).
pub trait RecordSource {
    /// The next record, or `None` at the end (a reader's [`RecordReader::tail`] then
    /// says how the file ended).
    fn next_record(&mut self) -> io::Result<Option<&Record>>;
}

impl RecordSource for std::slice::Iter<'_, Record> {
    fn next_record(&mut self) -> io::Result<Option<&Record>> {
        Ok(self.next())
    }
}

/// Reads records one at a time, in constant memory: one record's buffer, reused. The
/// same checks as [`Recording::parse`]: it ends at the first record cut short or
/// failing its CRC, and [`RecordReader::tail`] reports which.
pub struct RecordReader<R> {
    src: R,
    record: Record,
    /// Offset in the file of the next record (the magic counted).
    offset: u64,
    tail: Option<Tail>,
}

impl RecordReader<io::BufReader<File>> {
    /// Open a recording file and check its magic.
    pub fn open(path: &Path) -> Result<Self, RecordingError> {
        let file = File::open(path).map_err(|error| RecordingError::Io {
            path: path.to_owned(),
            error,
        })?;
        RecordReader::new(io::BufReader::with_capacity(256 * 1024, file)).map_err(|e| match e {
            None => RecordingError::NotARecording {
                path: path.to_owned(),
            },
            Some(error) => RecordingError::Io {
                path: path.to_owned(),
                error,
            },
        })
    }

    /// Read on from `offset` (one [`RecordReader::offset`] gave for this file): what a
    /// replay does when it goes back to a checkpoint.
    pub fn seek_to(&mut self, offset: u64) -> io::Result<()> {
        use std::io::Seek;
        self.src.seek(io::SeekFrom::Start(offset))?;
        self.offset = offset;
        self.tail = None;
        Ok(())
    }
}

impl<R: Read> RecordReader<R> {
    /// Start reading: the magic is checked here. `Err(None)`: not a recording;
    /// `Err(Some(e))`: the source failed.
    pub fn new(mut src: R) -> Result<Self, Option<io::Error>> {
        let mut magic = [0u8; MAGIC.len()];
        let n = read_full(&mut src, &mut magic).map_err(Some)?;
        if n < magic.len() || &magic != MAGIC {
            return Err(None);
        }
        Ok(RecordReader {
            src,
            record: Record {
                dir: Direction::Rx,
                t: 0.0,
                bytes: Vec::new(),
            },
            offset: MAGIC.len() as u64,
            tail: None,
        })
    }

    /// Offset of the next record in the file.
    pub fn offset(&self) -> u64 {
        self.offset
    }

    /// How the file ended, once [`RecordSource::next_record`] has returned `None`.
    pub fn tail(&self) -> Option<&Tail> {
        self.tail.as_ref()
    }

    /// [`RecordSource::next_record`] with the file's name on an error.
    pub fn next_record_at(&mut self, path: &Path) -> Result<Option<&Record>, RecordingError> {
        self.next_record().map_err(|error| RecordingError::Io {
            path: path.to_owned(),
            error,
        })
    }

    /// Log how the file ended when it did not end cleanly.
    pub fn warn_tail(&self, path: &Path) {
        match self.tail {
            Some(Tail::Truncated { bytes }) => log::warn!(
                "{}: the last {bytes} bytes are an unfinished record; skipped",
                path.display()
            ),
            Some(Tail::Damaged { offset }) => log::warn!(
                "{}: damaged record at byte {offset}; the rest is skipped",
                path.display()
            ),
            Some(Tail::Clean) | None => {}
        }
    }

    fn end(&mut self, tail: Tail) -> io::Result<Option<&Record>> {
        self.tail = Some(tail);
        Ok(None)
    }
}

impl<R: Read> RecordSource for RecordReader<R> {
    fn next_record(&mut self) -> io::Result<Option<&Record>> {
        if self.tail.is_some() {
            return Ok(None);
        }
        let damaged = Tail::Damaged {
            offset: usize::try_from(self.offset).unwrap_or(usize::MAX),
        };
        let mut head = [0u8; 13];
        let n = read_full(&mut self.src, &mut head)?;
        if n == 0 {
            return self.end(Tail::Clean);
        }
        if n < head.len() {
            return self.end(Tail::Truncated { bytes: n });
        }
        let dir = match head[0] {
            0 => Direction::Rx,
            1 => Direction::Tx,
            _ => return self.end(damaged),
        };
        let t = f64::from_le_bytes([
            head[1], head[2], head[3], head[4], head[5], head[6], head[7], head[8],
        ]);
        let len = u32::from_le_bytes([head[9], head[10], head[11], head[12]]);
        if len > MAX_RECORD || !t.is_finite() {
            return self.end(damaged);
        }
        let len = len as usize;
        let bytes = &mut self.record.bytes;
        bytes.resize(len + 4, 0);
        let got = read_full(&mut self.src, bytes)?;
        if got < len + 4 {
            return self.end(Tail::Truncated {
                bytes: head.len() + got,
            });
        }
        let stored =
            u32::from_le_bytes([bytes[len], bytes[len + 1], bytes[len + 2], bytes[len + 3]]);
        bytes.truncate(len);
        let mut crc = crc32fast::Hasher::new();
        crc.update(&head);
        crc.update(bytes);
        if crc.finalize() != stored {
            return self.end(damaged);
        }
        self.record.dir = dir;
        self.record.t = t;
        self.offset += (OVERHEAD + len) as u64;
        Ok(Some(&self.record))
    }
}

/// Read until `buf` is full or the source ends; the bytes read.
fn read_full<R: Read>(src: &mut R, buf: &mut [u8]) -> io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match src.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}

/// What one pass over a recording file found: its span, its record count and how it
/// ended (`export` to `.tlog` needs the span and the tail before it writes).
#[derive(Debug, Clone, PartialEq)]
pub struct Scan {
    pub span: Option<(f64, f64)>,
    pub records: u64,
    pub tail: Tail,
}

/// Read a recording file once, keeping nothing but its [`Scan`].
pub fn scan(path: &Path) -> Result<Scan, RecordingError> {
    let mut reader = RecordReader::open(path)?;
    let mut span: Option<(f64, f64)> = None;
    let mut records = 0;
    while let Some(r) = reader.next_record_at(path)? {
        span = Some(span.map_or((r.t, r.t), |(a, _)| (a, r.t)));
        records += 1;
    }
    reader.warn_tail(path);
    Ok(Scan {
        span,
        records,
        tail: reader.tail().cloned().unwrap_or(Tail::Clean),
    })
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
