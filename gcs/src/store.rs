//! `TelemetryStore`: every dictionary quantity's history, for hours, drawn at a cost
//! that depends on the plot's width rather than on how much is stored.
//!
//! Each downlink token has a [`Series`]: a ring of fixed-size chunks (the oldest chunk
//! is dropped when the series reaches its cap), each chunk carrying min/max summaries
//! over blocks of 16 and 256 samples. A per-pixel min/max query reads whole blocks
//! wherever a pixel covers them and raw samples only at the pixel's edges.
//!
//! A sample costs 8 bytes and a little: its value as an `f32`, and its time as an `f32`
//! offset from its chunk's first time (an `f64`). An offset is rounded by at most half
//! its last bit — 2 µs a minute into a chunk, 0.5 ms four hours in (a 1 Hz token's
//! chunk spans 68 minutes) — and rounding is monotonic, so a chunk's times stay in order.
//! Eight hours of full telemetry are then some 8 × 21 MB (issue 33).

use std::collections::VecDeque;

use hexa_protocol::{COUNT, TokenId};

/// Samples per chunk (a power of the block size).
const CHUNK: usize = 4096;
const BLOCK1: usize = 16;
const BLOCK2: usize = 256;

/// Default cap per series: 8 hours at 50 Hz.
pub const DEFAULT_CAP_SAMPLES: usize = 8 * 3600 * 50;

#[derive(Debug, Clone)]
struct Chunk {
    /// Time of the chunk's first sample, s.
    base: f64,
    /// Each sample's time after `base`, s.
    dt: Vec<f32>,
    v: Vec<f32>,
    /// (min, max) per 16 and per 256 samples (the last block may be partial).
    b1: Vec<(f32, f32)>,
    b2: Vec<(f32, f32)>,
}

impl Chunk {
    fn new(base: f64) -> Chunk {
        Chunk {
            base,
            dt: Vec::with_capacity(CHUNK),
            v: Vec::with_capacity(CHUNK),
            b1: Vec::with_capacity(CHUNK / BLOCK1),
            b2: Vec::with_capacity(CHUNK / BLOCK2),
        }
    }

    fn push(&mut self, t: f64, v: f32) {
        let i = self.v.len();
        self.dt.push((t - self.base) as f32);
        self.v.push(v);
        merge(&mut self.b1, i / BLOCK1, v);
        merge(&mut self.b2, i / BLOCK2, v);
    }

    fn len(&self) -> usize {
        self.v.len()
    }

    fn time(&self, i: usize) -> Option<f64> {
        self.dt.get(i).map(|&d| self.base + f64::from(d))
    }

    /// Keep the first `n` samples; the summaries of the blocks cut are recomputed.
    fn truncate(&mut self, n: usize) {
        self.dt.truncate(n);
        self.v.truncate(n);
        for (blocks, size) in [(&mut self.b1, BLOCK1), (&mut self.b2, BLOCK2)] {
            blocks.truncate(n.div_ceil(size));
            let whole = n / size;
            if whole < blocks.len() {
                let part = &self.v[whole * size..n];
                blocks[whole] = part
                    .iter()
                    .fold((f32::INFINITY, f32::NEG_INFINITY), |acc, &v| {
                        join(acc, (v, v))
                    });
            }
        }
    }

    fn bytes(&self) -> usize {
        std::mem::size_of::<Chunk>()
            + self.dt.capacity() * 4
            + self.v.capacity() * 4
            + (self.b1.capacity() + self.b2.capacity()) * 8
    }

    /// Min/max of samples [a, b) of this chunk.
    fn min_max(&self, a: usize, b: usize) -> Option<(f32, f32)> {
        if a >= b {
            return None;
        }
        let mut acc = (f32::INFINITY, f32::NEG_INFINITY);
        let mut i = a;
        while i < b {
            if i.is_multiple_of(BLOCK2) && i + BLOCK2 <= b {
                acc = join(acc, self.b2[i / BLOCK2]);
                i += BLOCK2;
            } else if i.is_multiple_of(BLOCK1) && i + BLOCK1 <= b {
                acc = join(acc, self.b1[i / BLOCK1]);
                i += BLOCK1;
            } else {
                let v = self.v[i];
                acc = join(acc, (v, v));
                i += 1;
            }
        }
        Some(acc)
    }
}

fn merge(blocks: &mut Vec<(f32, f32)>, idx: usize, v: f32) {
    if idx < blocks.len() {
        blocks[idx] = join(blocks[idx], (v, v));
    } else {
        blocks.push((v, v));
    }
}

fn join(a: (f32, f32), b: (f32, f32)) -> (f32, f32) {
    (a.0.min(b.0), a.1.max(b.1))
}

/// One pixel column of a decimated series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Column {
    /// Time at the column's centre, s.
    pub t: f64,
    pub min: f32,
    pub max: f32,
}

/// The history of one quantity: physical values against station time.
#[derive(Debug, Clone)]
pub struct Series {
    chunks: VecDeque<Chunk>,
    cap_chunks: usize,
    dropped: u64,
}

impl Series {
    pub fn new(cap_samples: usize) -> Series {
        Series {
            chunks: VecDeque::new(),
            cap_chunks: cap_samples.div_ceil(CHUNK).max(2),
            dropped: 0,
        }
    }

    /// Append a sample. Times must not go backwards; a sample older than the last is
    /// stored at the last time (a clock hiccup must not corrupt the order).
    pub fn push(&mut self, t: f64, v: f32) {
        let t = match self.last() {
            Some((lt, _)) if t < lt => lt,
            _ => t,
        };
        if self.chunks.back().is_none_or(|c| c.len() >= CHUNK) {
            if self.chunks.len() >= self.cap_chunks {
                self.chunks.pop_front();
                self.dropped += CHUNK as u64;
            }
            self.chunks.push_back(Chunk::new(t));
        }
        if let Some(c) = self.chunks.back_mut() {
            c.push(t, v);
        }
    }

    pub fn len(&self) -> usize {
        self.chunks.iter().map(Chunk::len).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.chunks.iter().all(|c| c.len() == 0)
    }

    /// Samples dropped at the old end because the series reached its cap.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    pub fn last(&self) -> Option<(f64, f32)> {
        let c = self.chunks.back()?;
        Some((c.time(c.len().checked_sub(1)?)?, *c.v.last()?))
    }

    pub fn first_time(&self) -> Option<f64> {
        self.chunks.front().and_then(|c| c.time(0))
    }

    /// Samples ever pushed: those held and those dropped at the old end. A
    /// [`StoreMark`] keeps this to [`Series::truncate`] back to.
    pub fn pushed(&self) -> u64 {
        self.dropped + self.len() as u64
    }

    /// Forget every sample after the first `pushed` ever pushed (a replay going back in
    /// time). False, and nothing changes, when some of those to keep were dropped.
    pub fn truncate(&mut self, pushed: u64) -> bool {
        let Some(keep) = pushed.checked_sub(self.dropped) else {
            return false;
        };
        let keep = usize::try_from(keep).unwrap_or(usize::MAX);
        if keep >= self.len() {
            return true;
        }
        self.chunks.truncate(keep.div_ceil(CHUNK));
        if let Some(c) = self.chunks.back_mut() {
            c.truncate(keep - (keep.div_ceil(CHUNK) - 1) * CHUNK);
        }
        true
    }

    /// Bytes held (capacity, not length).
    pub fn bytes(&self) -> usize {
        self.chunks.iter().map(Chunk::bytes).sum()
    }

    /// Every sample, oldest first (for tests and export).
    pub fn iter(&self) -> impl Iterator<Item = (f64, f32)> + '_ {
        self.chunks.iter().flat_map(|c| {
            c.dt.iter()
                .map(|&d| c.base + f64::from(d))
                .zip(c.v.iter().copied())
        })
    }

    /// Samples from the one a view starting at `t` starts with — the first exactly at
    /// `t`, else the last before it, else the first of all — onward, oldest first,
    /// without walking the hours before it.
    pub fn iter_from(&self, t: f64) -> impl Iterator<Item = (f64, f32)> + '_ {
        let len = self.len();
        let i = self.lower_bound(0, len, t);
        let start = if i < len && self.time_at(i) == t {
            i
        } else {
            i.saturating_sub(1)
        };
        (start..len).filter_map(move |k| {
            let c = self.chunks.get(k / CHUNK)?;
            Some((c.time(k % CHUNK)?, *c.v.get(k % CHUNK)?))
        })
    }

    /// Time of the sample at position `i` (0 = oldest retained). Chunks are full except
    /// the last, so this is two divisions, no search.
    fn time_at(&self, i: usize) -> f64 {
        self.chunks
            .get(i / CHUNK)
            .and_then(|c| c.time(i % CHUNK))
            .unwrap_or(f64::INFINITY)
    }

    /// First position in [lo, hi) with time ≥ `t` (or `hi`).
    fn lower_bound(&self, mut lo: usize, mut hi: usize, t: f64) -> usize {
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.time_at(mid) < t {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// First position at or after `from` with time ≥ `t`, searching near `guess`:
    /// samples arrive at a nearly steady rate, so the guess is close, and the search
    /// touches a few nearby cache lines instead of bisecting the whole hour.
    fn seek(&self, from: usize, end: usize, guess: usize, t: f64) -> usize {
        let guess = guess.clamp(from, end);
        let (mut lo, mut hi);
        if self.time_at(guess) < t {
            // Gallop forward.
            lo = guess + 1;
            let mut step = 1;
            hi = (lo + step).min(end);
            while hi < end && self.time_at(hi) < t {
                lo = hi + 1;
                step *= 2;
                hi = (lo + step).min(end);
            }
        } else {
            // Gallop backward.
            hi = guess;
            let mut step = 1;
            lo = hi.saturating_sub(step).max(from);
            while lo > from && self.time_at(lo) >= t {
                hi = lo;
                step *= 2;
                lo = lo.saturating_sub(step).max(from);
            }
        }
        self.lower_bound(lo, hi, t)
    }

    /// Min/max of positions [a, b).
    fn min_max_range(&self, a: usize, b: usize) -> Option<(f32, f32)> {
        let mut acc: Option<(f32, f32)> = None;
        let mut i = a;
        while i < b {
            let ci = i / CHUNK;
            let Some(c) = self.chunks.get(ci) else { break };
            let start = i % CHUNK;
            let stop = (b - ci * CHUNK).min(c.len());
            if let Some(m) = c.min_max(start, stop) {
                acc = Some(acc.map_or(m, |x| join(x, m)));
            }
            i = ci * CHUNK + stop.max(start + 1);
        }
        acc
    }

    /// Per-pixel min/max over [t0, t1] in `columns` columns; columns without samples
    /// are left out. The cost grows with the number of columns and only
    /// logarithmically with the samples in the window.
    pub fn decimate(&self, t0: f64, t1: f64, columns: usize) -> Vec<Column> {
        let mut out = Vec::with_capacity(columns);
        if columns == 0 || t1 <= t0 {
            return out;
        }
        let len = self.len();
        let mut i = self.lower_bound(0, len, t0);
        let end = self.lower_bound(i, len, t1 + f64::EPSILON.max(t1.abs() * f64::EPSILON));
        let dt = (t1 - t0) / columns as f64;
        let per_column = (end - i) as f64 / columns as f64;
        for k in 0..columns {
            if i >= end {
                break;
            }
            let a = t0 + dt * k as f64;
            let j = if k + 1 == columns {
                end
            } else {
                let guess = i + per_column.round() as usize;
                self.seek(i, end, guess, a + dt)
            };
            if let Some((min, max)) = self.min_max_range(i, j) {
                out.push(Column {
                    t: a + dt / 2.0,
                    min,
                    max,
                });
            }
            i = j;
        }
        out
    }
}

/// Columns of one series remembered between frames.
///
/// Columns are aligned to multiples of their width (`k·dt … (k+1)·dt`), so a window
/// that follows the clock keeps most of its columns from one frame to the next. A
/// column is final once a later sample exists (samples arrive in time order); only the
/// newest column or two and those that scrolled in are computed again, so a frame costs
/// the same with ten seconds or ten hours behind it.
#[derive(Debug, Clone, Default)]
pub struct ColumnCache {
    dt: f64,
    /// Bucket index of `cols[0]`.
    first: i64,
    /// Min/max per bucket; `None` for an empty bucket.
    cols: VecDeque<Option<(f32, f32)>>,
    /// Buckets before this index are final.
    final_before: i64,
}

impl Series {
    /// Decimate [t0, t1] into columns of width (t1 − t0)/columns aligned to multiples
    /// of that width, reusing `cache` where the columns are final.
    pub fn decimate_cached(
        &self,
        cache: &mut ColumnCache,
        t0: f64,
        t1: f64,
        columns: usize,
    ) -> Vec<Column> {
        let mut out = Vec::with_capacity(columns + 1);
        if columns == 0 || t1 <= t0 || self.is_empty() {
            return out;
        }
        let dt = (t1 - t0) / columns as f64;
        if (cache.dt - dt).abs() > dt * 1e-9 {
            *cache = ColumnCache {
                dt,
                first: 0,
                cols: VecDeque::new(),
                final_before: i64::MIN,
            };
        }
        let k0 = (t0 / dt).floor() as i64;
        let k1 = (t1 / dt).floor() as i64;
        // Drop what scrolled out; forget what may still change.
        if cache.cols.is_empty() || k0 < cache.first || k0 > cache.first + cache.cols.len() as i64 {
            cache.first = k0;
            cache.cols.clear();
        }
        while cache.first < k0 && !cache.cols.is_empty() {
            cache.cols.pop_front();
            cache.first += 1;
        }
        let keep = cache
            .final_before
            .saturating_sub(cache.first)
            .clamp(0, cache.cols.len() as i64) as usize;
        cache.cols.truncate(keep);
        // Compute the missing buckets in one forward pass.
        let len = self.len();
        let from_k = cache.first + cache.cols.len() as i64;
        let mut i = self.lower_bound(0, len, from_k as f64 * dt);
        let last_t = self.last().map_or(f64::NEG_INFINITY, |l| l.0);
        for k in from_k..=k1 {
            let b = (k + 1) as f64 * dt;
            let j = if i < len {
                self.seek(i, len, i + 1, b)
            } else {
                len
            };
            cache.cols.push_back(self.min_max_range(i, j));
            i = j;
        }
        // A bucket is final when a sample at or after its end exists.
        cache.final_before = ((last_t / dt).floor() as i64).min(k1 + 1);
        for (n, c) in cache.cols.iter().enumerate() {
            let k = cache.first + n as i64;
            if k > k1 {
                break;
            }
            if let Some((min, max)) = c {
                out.push(Column {
                    t: (k as f64 + 0.5) * dt,
                    min: *min,
                    max: *max,
                });
            }
        }
        out
    }
}

/// A command the station sent, kept on the telemetry's time axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SentCommand {
    pub t: f64,
    pub id: TokenId,
    pub value: i32,
}

/// A flight command the operator's gesture gave the vehicle, as the vehicle reported
/// it (`oi`), kept on the same time axis as the station's own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GestureCommand {
    /// Station time of the report, s.
    pub t: f64,
    /// The flight command the gesture was (`Ct`, `Cl`, `Cp`, `Cr`).
    pub id: TokenId,
    /// The vehicle's state table refused it.
    pub refused: bool,
}

/// A store's position, from [`TelemetryStore::mark`].
#[derive(Debug, Clone, PartialEq)]
pub struct StoreMark {
    pushed: Vec<u64>,
    commands: usize,
    gesture_commands: usize,
    latest: Vec<Option<(f64, i32)>>,
    by_cycle: Vec<[Option<(i32, i32)>; CYCLE_SLOTS]>,
    cycle: Option<i32>,
}

impl StoreMark {
    /// Bytes the mark holds.
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<StoreMark>()
            + self.pushed.capacity() * 8
            + self.latest.capacity() * std::mem::size_of::<Option<(f64, i32)>>()
            + self.by_cycle.capacity() * std::mem::size_of::<[Option<(i32, i32)>; CYCLE_SLOTS]>()
    }
}

/// Values kept per token with their cycle ([`TelemetryStore::value_as_of_cycle`]).
pub const CYCLE_SLOTS: usize = 4;

/// Every downlink quantity's [`Series`], indexed by token, plus the commands sent.
#[derive(Debug, Clone)]
pub struct TelemetryStore {
    series: Vec<Series>,
    commands: Vec<SentCommand>,
    gesture_commands: Vec<GestureCommand>,
    /// Last wire value of every token, and when it arrived.
    latest: Vec<Option<(f64, i32)>>,
    /// Per token, its last [`CYCLE_SLOTS`] wire values with the telemetry cycle (the
    /// `tm` before them, ms) each belongs to, newest first: one station step may take in
    /// the end of one cycle and the start of the next (several, when it lags: a replay
    /// at 16×), and a message must not take a value from a cycle after its own (SPEC §3:
    /// the tokens after a `tm` belong to that time).
    by_cycle: Vec<[Option<(i32, i32)>; CYCLE_SLOTS]>,
    /// The `tm` of the cycle arriving now.
    cycle: Option<i32>,
}

impl Default for TelemetryStore {
    fn default() -> TelemetryStore {
        TelemetryStore::with_cap(DEFAULT_CAP_SAMPLES)
    }
}

impl TelemetryStore {
    pub fn with_cap(cap_samples: usize) -> TelemetryStore {
        TelemetryStore {
            series: (0..COUNT).map(|_| Series::new(cap_samples)).collect(),
            commands: Vec::new(),
            gesture_commands: Vec::new(),
            latest: vec![None; COUNT],
            by_cycle: vec![[None; CYCLE_SLOTS]; COUNT],
            cycle: None,
        }
    }

    /// Store a decoded token received at station time `t`.
    pub fn record(&mut self, t: f64, id: TokenId, wire: i32) {
        let phys = id.entry().to_physical_f32(wire);
        if let Some(s) = self.series.get_mut(id as usize) {
            s.push(t, phys);
        }
        if let Some(l) = self.latest.get_mut(id as usize) {
            *l = Some((t, wire));
        }
        if id == TokenId::Clock {
            // The vehicle's clock went back: a reboot. Its earlier cycles are no
            // earlier than the new ones; forget them.
            if self.cycle.is_some_and(|c| wire < c) {
                self.by_cycle.fill([None; CYCLE_SLOTS]);
            }
            self.cycle = Some(wire);
        }
        if let (Some(c), Some(slots)) = (self.cycle, self.by_cycle.get_mut(id as usize)) {
            slots.rotate_right(1);
            slots[0] = Some((c, wire));
        }
    }

    /// The telemetry cycle (its `tm`, ms) the latest value of `id` arrived in.
    pub fn cycle_of_latest(&self, id: TokenId) -> Option<i32> {
        self.by_cycle.get(id as usize)?[0].map(|(c, _)| c)
    }

    /// The wire value `id` had as of cycle `cycle`: sent in it, or held from an earlier
    /// one. Only when every value kept is from a later cycle (a step more than
    /// [`CYCLE_SLOTS`] cycles behind) the oldest of them: near, rather than none.
    pub fn value_as_of_cycle(&self, id: TokenId, cycle: i32) -> Option<i32> {
        let slots = self.by_cycle.get(id as usize)?;
        let mut known = slots.iter().flatten();
        known
            .clone()
            .find(|(c, _)| *c <= cycle)
            .or_else(|| known.next_back())
            .map(|(_, v)| *v)
    }

    pub fn record_command(&mut self, t: f64, id: TokenId, value: i32) {
        self.commands.push(SentCommand { t, id, value });
    }

    /// A flight command a gesture gave, reported by the vehicle at station time `t`.
    pub fn record_gesture_command(&mut self, t: f64, id: TokenId, refused: bool) {
        self.gesture_commands
            .push(GestureCommand { t, id, refused });
    }

    pub fn gesture_commands(&self) -> &[GestureCommand] {
        &self.gesture_commands
    }

    pub fn series(&self, id: TokenId) -> &Series {
        // `series` has one entry per dictionary row, so the index always exists.
        &self.series[id as usize]
    }

    pub fn commands(&self) -> &[SentCommand] {
        &self.commands
    }

    /// Latest wire value and its arrival time.
    pub fn latest(&self, id: TokenId) -> Option<(f64, i32)> {
        self.latest.get(id as usize).copied().flatten()
    }

    pub fn latest_value(&self, id: TokenId) -> Option<i32> {
        self.latest(id).map(|(_, v)| v)
    }

    /// Latest physical value.
    pub fn latest_physical(&self, id: TokenId) -> Option<f64> {
        self.latest_value(id).map(|v| id.entry().to_physical(v))
    }

    /// Newest time in the store.
    pub fn last_time(&self) -> Option<f64> {
        self.latest
            .iter()
            .flatten()
            .map(|(t, _)| *t)
            .reduce(f64::max)
    }

    pub fn bytes(&self) -> usize {
        self.series.iter().map(Series::bytes).sum::<usize>()
            + self.commands.capacity() * std::mem::size_of::<SentCommand>()
            + self.gesture_commands.capacity() * std::mem::size_of::<GestureCommand>()
    }

    pub fn total_samples(&self) -> usize {
        self.series.iter().map(Series::len).sum()
    }

    /// Where the store is now, to [`TelemetryStore::rewind`] to later: what a replay
    /// keeps at its checkpoints. Small: a count per series and the latest values.
    pub fn mark(&self) -> StoreMark {
        StoreMark {
            pushed: self.series.iter().map(Series::pushed).collect(),
            commands: self.commands.len(),
            gesture_commands: self.gesture_commands.len(),
            latest: self.latest.clone(),
            by_cycle: self.by_cycle.clone(),
            cycle: self.cycle,
        }
    }

    /// Back to exactly what the store held at `mark` (taken from this store, earlier):
    /// later samples and commands are forgotten. False, and the store is cleared, when
    /// the series have since dropped samples the mark still held (past their cap).
    pub fn rewind(&mut self, mark: &StoreMark) -> bool {
        let all = self
            .series
            .iter_mut()
            .zip(&mark.pushed)
            .all(|(s, &n)| s.pushed() >= n && n >= s.dropped());
        if !all || mark.pushed.len() != self.series.len() {
            self.clear();
            return false;
        }
        for (s, &n) in self.series.iter_mut().zip(&mark.pushed) {
            s.truncate(n);
        }
        self.commands.truncate(mark.commands);
        self.gesture_commands.truncate(mark.gesture_commands);
        self.latest.clone_from(&mark.latest);
        self.by_cycle.clone_from(&mark.by_cycle);
        self.cycle = mark.cycle;
        true
    }

    pub fn clear(&mut self) {
        *self = TelemetryStore::with_cap(
            self.series
                .first()
                .map_or(DEFAULT_CAP_SAMPLES, |s| s.cap_chunks * CHUNK),
        );
    }
}

#[cfg(test)]
mod cycle_tests {
    use super::*;

    #[test]
    fn values_as_of_a_cycle_are_never_later_ones_and_a_reboot_forgets_the_old() {
        let mut s = TelemetryStore::with_cap(64);
        // Before any `tm`: no cycle known.
        s.record(0.0, TokenId::GyroX, 5);
        assert_eq!(s.cycle_of_latest(TokenId::GyroX), None);
        for (tm, gyro) in [(100, 1), (133, 2), (166, 3)] {
            s.record(0.1, TokenId::Clock, tm);
            s.record(0.1, TokenId::GyroX, gyro);
        }
        assert_eq!(s.cycle_of_latest(TokenId::GyroX), Some(166));
        assert_eq!(s.value_as_of_cycle(TokenId::GyroX, 133), Some(2));
        assert_eq!(s.value_as_of_cycle(TokenId::GyroX, 150), Some(2), "held");
        assert_eq!(s.value_as_of_cycle(TokenId::GyroX, 500), Some(3));
        // Older than anything kept: the oldest kept, not nothing.
        assert_eq!(s.value_as_of_cycle(TokenId::GyroX, 50), Some(1));
        // Only CYCLE_SLOTS are kept.
        for (tm, gyro) in [(200, 4), (233, 5), (266, 6)] {
            s.record(0.2, TokenId::Clock, tm);
            s.record(0.2, TokenId::GyroX, gyro);
        }
        assert_eq!(s.value_as_of_cycle(TokenId::GyroX, 133), Some(3));
        // A reboot: the clock starts again; the old cycles are forgotten.
        s.record(0.3, TokenId::Clock, 1);
        assert_eq!(s.value_as_of_cycle(TokenId::GyroX, 1), None);
        s.record(0.3, TokenId::GyroX, 9);
        assert_eq!(s.value_as_of_cycle(TokenId::GyroX, 1), Some(9));
    }
}
