//! How often the window may redraw. On a GPU a frame of this window costs a millisecond
//! or two; on a CPU rasterizer (Mesa llvmpipe on a VM, or a laptop without GPU drivers)
//! it was measured at 100–200 ms of CPU, so 30 Hz would take every core of the machine
//! the link, the core thread and the embedded vehicle share. [`DrawBudget`] watches the
//! process's CPU time and steers the redraw period so the station uses
//! [`TARGET_CORES`], under [`CPU_BUDGET_CORES`]; down to the focused rate when drawing
//! is cheap. No duty of the station depends on it: they run on the core thread.

/// What the whole station process may use, in cores, averaged over a few seconds.
pub const CPU_BUDGET_CORES: f64 = 0.8;
/// What the redraw period is steered to: under the budget by the spread of a 2 s
/// reading of a steady window (a few per cent), so the average stays within it.
pub const TARGET_CORES: f64 = 0.75;
/// Readings within this fraction of the target leave the period alone (no hunting).
const DEADBAND: f64 = 0.05;
/// The longest redraw period the budget will choose while the window is visible, s.
pub const LONGEST_PERIOD_S: f64 = 1.0;
/// How often the budget looks at the CPU time, s.
const SAMPLE_EVERY_S: f64 = 2.0;

/// CPU seconds the process has used (user + system, all threads), if the platform
/// tells: the process CPU clock, as the benches read theirs.
pub fn process_cpu_seconds() -> Option<f64> {
    #[cfg(unix)]
    {
        use nix::time::{ClockId, clock_gettime};
        let t = clock_gettime(ClockId::CLOCK_PROCESS_CPUTIME_ID).ok()?;
        Some(t.tv_sec() as f64 + t.tv_nsec() as f64 * 1e-9)
    }
    #[cfg(not(unix))]
    {
        None
    }
}

#[derive(Debug, Clone)]
pub struct DrawBudget {
    /// The redraw period chosen now, s.
    period_s: f64,
    /// The shortest period allowed (the focused rate), s.
    shortest_s: f64,
    last: Option<(f64, f64)>,
    /// Cores the process used over the last sample.
    pub used_cores: Option<f64>,
}

impl DrawBudget {
    pub fn new(shortest_s: f64) -> DrawBudget {
        DrawBudget {
            period_s: shortest_s,
            shortest_s,
            last: None,
            used_cores: None,
        }
    }

    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// Called every frame at `now` (wall seconds); asks `cpu_s` for the process's CPU
    /// seconds only every [`SAMPLE_EVERY_S`].
    pub fn observe(&mut self, now: f64, cpu_s: impl FnOnce() -> Option<f64>) {
        if self.last.is_some_and(|(t0, _)| now - t0 < SAMPLE_EVERY_S) {
            return;
        }
        let Some(cpu) = cpu_s() else {
            return;
        };
        let Some((t0, c0)) = self.last.replace((now, cpu)) else {
            return;
        };
        let dt = now - t0;
        let used = ((cpu - c0) / dt).max(0.0);
        self.used_cores = Some(used);
        // Steered towards the target, not merely kept under the budget: a window that
        // stopped anywhere below it (the old rule left 0.48–0.8 cores alone) drew up to
        // 1.7 times fewer frames than the budget pays for. Scaling the period by the
        // ratio converges without overshoot: the part of the CPU that does not draw
        // (the link, the embedded vehicle) does not scale with it. Faster by at most
        // a fifth per reading, slower at once.
        let ratio = used / TARGET_CORES;
        if (ratio - 1.0).abs() > DEADBAND {
            self.period_s *= ratio.clamp(0.8, 4.0);
        }
        self.period_s = self.period_s.clamp(self.shortest_s, LONGEST_PERIOD_S);
    }
}

/// Frames actually drawn, for the log (`RUST_LOG=hexa_gcs=debug`).
#[derive(Debug, Default)]
pub struct FrameMeter {
    frames: u32,
    since: Option<f64>,
}

/// When the process started, as near as the station knows: `main` calls this first.
pub fn process_start() -> std::time::Instant {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    *START.get_or_init(std::time::Instant::now)
}

impl FrameMeter {
    pub fn frame(&mut self, now: f64, budget: &DrawBudget) {
        if self.since.is_none() {
            // How long the operator waited for a window: a replay of hours is read
            // before it (PERFORMANCE.md, issue 33).
            log::info!(
                "first frame drawn {:.2} s after start",
                process_start().elapsed().as_secs_f64()
            );
        }
        let since = *self.since.get_or_insert(now);
        self.frames += 1;
        if now - since >= 10.0 {
            log::debug!(
                "window: {:.1} frames/s over {:.0} s; redraw period {:.3} s; process {}",
                f64::from(self.frames) / (now - since),
                now - since,
                budget.period_s(),
                budget
                    .used_cores
                    .map_or("?".to_owned(), |c| format!("{c:.2} cores")),
            );
            self.frames = 0;
            self.since = Some(now);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_expensive_window_slows_down_and_a_cheap_one_returns_to_its_rate() {
        let mut b = DrawBudget::new(1.0 / 30.0);
        let mut cpu = 0.0;
        let mut t = 0.0;
        // Drawing at 1.5 cores: the period grows until the process fits the budget.
        for _ in 0..10 {
            t += 2.0;
            cpu += 2.0 * 1.5;
            b.observe(t, || Some(cpu));
        }
        assert!(b.period_s() > 1.5 / 30.0, "{}", b.period_s());
        assert!(b.period_s() <= LONGEST_PERIOD_S);
        // Cheap again (0.1 core): back to 30 Hz, never faster.
        for _ in 0..40 {
            t += 2.0;
            cpu += 2.0 * 0.1;
            b.observe(t, || Some(cpu));
        }
        assert!((b.period_s() - 1.0 / 30.0).abs() < 1e-12);
        // At the target: left alone.
        let before = b.period_s();
        t += 2.0;
        cpu += 2.0 * TARGET_CORES * 1.02;
        b.observe(t, || Some(cpu));
        assert_eq!(b.period_s(), before);
    }

    /// A window whose frames cost `frame_s` of CPU beside `rest` cores of other work,
    /// drawn every period: where the budget settles it, in cores.
    fn settle(frame_s: f64, rest: f64) -> (f64, f64) {
        let mut b = DrawBudget::new(1.0 / 30.0);
        let (mut t, mut cpu) = (0.0, 0.0);
        let mut used = 0.0;
        b.observe(t, || Some(cpu));
        for _ in 0..60 {
            used = rest + frame_s / b.period_s();
            t += 2.0;
            cpu += 2.0 * used;
            b.observe(t, || Some(cpu));
        }
        (used, b.period_s())
    }

    #[test]
    fn the_period_settles_where_the_process_uses_its_target() {
        // 50 ms a frame and 0.08 core of link and vehicle: 13.4 frames/s at 0.75 cores.
        // The old rule stopped anywhere from 0.48 to 0.8 cores (it stopped a window
        // measured this way at 0.62 cores and 14.4 frames/s).
        for (frame_s, rest) in [(0.050, 0.08), (0.030, 0.08), (0.120, 0.0), (0.045, 0.3)] {
            let (used, period) = settle(frame_s, rest);
            assert!(
                (used - TARGET_CORES).abs() <= DEADBAND * TARGET_CORES + 1e-9,
                "{frame_s} s a frame: {used} cores at a period of {period} s"
            );
            assert!(used <= CPU_BUDGET_CORES);
        }
        // A window cheap enough draws at its full rate, under the target.
        let (used, period) = settle(0.005, 0.08);
        assert!((period - 1.0 / 30.0).abs() < 1e-12 && used < TARGET_CORES);
    }

    #[test]
    fn the_cpu_time_is_read_only_when_a_sample_is_due() {
        let mut b = DrawBudget::new(0.05);
        let mut reads = 0;
        for k in 0..100 {
            // A frame every 50 ms for 5 s.
            b.observe(f64::from(k) * 0.05, || {
                reads += 1;
                Some(0.0)
            });
        }
        assert_eq!(reads, 3, "at 0, 2 and 4 s");
    }

    #[test]
    fn no_cpu_reading_changes_nothing() {
        let mut b = DrawBudget::new(0.05);
        b.observe(10.0, || None);
        b.observe(20.0, || None);
        assert_eq!(b.period_s(), 0.05);
    }

    #[test]
    fn this_process_has_a_cpu_time_that_counts_its_work() {
        if cfg!(unix) {
            let a = process_cpu_seconds().expect("the process CPU clock");
            let mut x = 0u64;
            for k in 0..50_000_000u64 {
                x = x.wrapping_add(k * k);
            }
            std::hint::black_box(x);
            let b = process_cpu_seconds().expect("the process CPU clock");
            // Tens of ms of work on any machine; the clock counts in ns, not ticks.
            assert!(b > a, "{a} → {b}");
        }
    }
}
