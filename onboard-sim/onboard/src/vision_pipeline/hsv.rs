//! RGB → HSV and the colour threshold, in one pass over the pixels (SPEC §8).
//!
//! Which HSV: OpenCV's 8-bit `COLOR_RGB2HSV` as its documentation defines it (not
//! `RGB2HSV_FULL`): V = max(R,G,B); S = 255·(V − min)/V (0 when V = 0); H in degrees
//! 60·(G − B)/(V − min) when V = R, 120 + 60·(B − R)/(V − min) when V = G, 240 +
//! 60·(R − G)/(V − min) when V = B, +360 if negative, then halved to fit a byte
//! (0 … 179; 0 when V = min). Each is rounded to the nearest integer, halves up.
//!
//! The arithmetic here is exact integer arithmetic of that formula, so the mask equals a
//! floating-point implementation of it on every colour. `cv::cvtColor` itself uses
//! 12-bit fixed-point reciprocal tables, which round a value lying within about 0.03 of
//! a half the other way: measured over all 2²⁴ colours, its S differs from the formula by
//! ±1 on 0.7 % of them and its H by ±1 on 1.7 %, never by more.
//!
//! The threshold pass never divides: "H rounds to at least a" becomes a comparison of
//! two products, so each pixel is a handful of integer operations; on AVX2 CPUs sixteen
//! at a time ([`super::threshold_avx2`]), each frame straight into the packed mask.

use super::morphology::BitMask;
#[cfg(target_arch = "x86_64")]
use super::threshold_avx2::{self, SectorLimits};

/// Accepted colours, in OpenCV's 8-bit HSV (H 0 … 179, S and V 0 … 255).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ColourThresholds {
    /// The hue band runs from `hue_from` up to `hue_to`, both included; when `hue_from`
    /// is above `hue_to` it wraps through 179 → 0 (red: 170 … 179 and 0 … 10).
    pub hue_from: u8,
    pub hue_to: u8,
    /// Least saturation accepted.
    pub sat_min: u8,
    /// Least value (brightness) accepted.
    pub val_min: u8,
}

impl Default for ColourThresholds {
    /// The red target (SPEC §8): H ≤ 10 or H ≥ 170, S ≥ 120, V ≥ 70.
    fn default() -> ColourThresholds {
        ColourThresholds {
            hue_from: 170,
            hue_to: 10,
            sat_min: 120,
            val_min: 70,
        }
    }
}

impl ColourThresholds {
    /// Whether an 8-bit hue lies in the band.
    pub fn hue_in_band(&self, h: u8) -> bool {
        if self.hue_from <= self.hue_to {
            (self.hue_from..=self.hue_to).contains(&h)
        } else {
            h >= self.hue_from || h <= self.hue_to
        }
    }

    /// Whether an HSV triple passes all three thresholds (the AND of the three masks).
    pub fn accepts(&self, (h, s, v): (u8, u8, u8)) -> bool {
        self.hue_in_band(h) && s >= self.sat_min && v >= self.val_min
    }
}

/// The hue numerator, doubled (H = T / 2d, rounded): with d = max − min,
/// T = 60·num + 2·base·d where (num, base) is (G − B, 0), (B − R, 60) or (R − G, 120)
/// as R, G or B is the largest (R first on ties, as OpenCV), base 180 for a red-max
/// pixel with a negative numerator. T ∈ [−d, 360d].
#[inline(always)]
fn hue_numerator(r: i32, g: i32, b: i32, v: i32, d: i32) -> i32 {
    let (num, base) = if v == r {
        let n = g - b;
        (n, if n < 0 { 180 } else { 0 })
    } else if v == g {
        (b - r, 60)
    } else {
        (r - g, 120)
    };
    let t = 60 * num + 2 * base * d;
    // H would round to 180, which is 0 on the circle.
    if t >= 359 * d { t - 360 * d } else { t }
}

/// Exact 8-bit HSV of one colour (the formula above, with a division). For tests, the
/// station and single pixels; the threshold pass does not call it.
pub fn hsv(r: u8, g: u8, b: u8) -> (u8, u8, u8) {
    let (r, g, b) = (i32::from(r), i32::from(g), i32::from(b));
    let v = r.max(g).max(b);
    let d = v - r.min(g).min(b);
    if d == 0 {
        return (0, 0, v as u8);
    }
    // round(x / y) for x ≥ 0, y > 0, halves up: (2x + y) / 2y.
    let s = (2 * 255 * d + v) / (2 * v);
    let t = hue_numerator(r, g, b, v, d);
    let h = (t + d).div_euclid(2 * d);
    (h as u8, s as u8, v as u8)
}

/// The comparison constants of one threshold set, worked out once per frame.
#[derive(Debug, Clone, Copy)]
struct Limits {
    /// H ≥ a ⟺ T ≥ (2a − 1)·d; H ≤ b ⟺ T < (2b + 1)·d.
    hue_lo_k: i32,
    hue_hi_k: i32,
    wraps: bool,
    /// Grey pixels (d = 0) have H = 0.
    zero_hue_in_band: bool,
    /// S ≥ s ⟺ 510·d ≥ (2s − 1)·v, for s ≥ 1 and d > 0.
    sat_k: i32,
    sat_any: bool,
    val_min: i32,
}

impl Limits {
    fn new(t: &ColourThresholds) -> Limits {
        Limits {
            hue_lo_k: 2 * i32::from(t.hue_from) - 1,
            hue_hi_k: 2 * i32::from(t.hue_to) + 1,
            wraps: t.hue_from > t.hue_to,
            zero_hue_in_band: t.hue_in_band(0),
            sat_k: 2 * i32::from(t.sat_min) - 1,
            sat_any: t.sat_min == 0,
            val_min: i32::from(t.val_min),
        }
    }

    /// Branch-free, so that the compiler can run it on several pixels at once.
    #[inline(always)]
    fn accepts(&self, r: i32, g: i32, b: i32) -> bool {
        let v = r.max(g).max(b);
        let d = v - r.min(g).min(b);
        let is_r = v == r;
        let is_g = !is_r & (v == g);
        let num = select(is_r, g - b, select(is_g, b - r, r - g));
        let base = select(is_r, select(num < 0, 180, 0), select(is_g, 60, 120));
        let t = 60 * num + 2 * base * d;
        let t = select(t >= 359 * d, t - 360 * d, t);
        let above_lo = t >= self.hue_lo_k * d;
        let below_hi = t < self.hue_hi_k * d;
        let in_band = if self.wraps {
            above_lo | below_hi
        } else {
            above_lo & below_hi
        };
        let hue = select(d == 0, self.zero_hue_in_band as i32, in_band as i32) != 0;
        let sat = self.sat_any | ((d > 0) & (510 * d >= self.sat_k * v));
        hue & sat & (v >= self.val_min)
    }
}

#[inline(always)]
fn select(c: bool, a: i32, b: i32) -> i32 {
    if c { a } else { b }
}

/// Threshold a row-major RGB frame (3 bytes a pixel) of `width` × `height` into `out`,
/// packed 64 pixels a word (what the morphology and the labeller read): set where the
/// colour passes all three thresholds. Rows that `rgb` does not hold stay clear.
pub fn threshold_packed(
    rgb: &[u8],
    width: usize,
    height: usize,
    thresholds: &ColourThresholds,
    out: &mut BitMask,
) {
    threshold_packed_dispatched(rgb, width, height, thresholds, out);
}

/// [`threshold_packed`] by the portable integer loop only, whatever the CPU: the same
/// mask (a unit test holds them equal), for the benches to weigh the AVX2 lanes alone.
pub fn threshold_packed_portable(
    rgb: &[u8],
    width: usize,
    height: usize,
    thresholds: &ColourThresholds,
    out: &mut BitMask,
) {
    threshold_rows(rgb, width, height, thresholds, out, |_, _| false);
}

/// The AVX2 lanes where the CPU has them (`multiversion` detects it once, as for the
/// camera renderer and the gesture scorer), the portable loop elsewhere. In the AVX2
/// clone the compiler knows the feature is on, so calling the lanes needs no `unsafe`.
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn threshold_packed_dispatched(
    rgb: &[u8],
    width: usize,
    height: usize,
    thresholds: &ColourThresholds,
    out: &mut BitMask,
) {
    multiversion::target::match_target! {
        "x86_64+avx2" => {
            let t = thresholds;
            let lanes = SectorLimits::new(t.hue_from, t.hue_to, t.sat_min, t.val_min);
            threshold_rows(rgb, width, height, thresholds, out, |whole, words| {
                threshold_avx2::threshold_words(&lanes, whole, words);
                true
            });
        }
        _ => threshold_rows(rgb, width, height, thresholds, out, |_, _| false),
    }
}

/// Row by row: `whole_words` thresholds a row's whole 64-pixel words if it can (and says
/// so); the portable loop does them otherwise, and always the row's last partial word.
#[inline(always)]
fn threshold_rows(
    rgb: &[u8],
    width: usize,
    height: usize,
    thresholds: &ColourThresholds,
    out: &mut BitMask,
    mut whole_words: impl FnMut(&[u8], &mut [u64]) -> bool,
) {
    out.reset(width, height);
    if width == 0 {
        return;
    }
    let limits = Limits::new(thresholds);
    let full = width / 64;
    for (row, px) in rgb.chunks_exact(3 * width).take(height).enumerate() {
        let words = out.row_mut(row);
        let (whole, tail) = px.split_at(3 * 64 * full);
        if !whole_words(whole, &mut words[..full]) {
            for (chunk, word) in whole.chunks_exact(3 * 64).zip(words.iter_mut()) {
                *word = scalar_word(&limits, chunk);
            }
        }
        if !tail.is_empty() {
            words[full] = scalar_word(&limits, tail);
        }
    }
}

/// Up to 64 pixels into one mask word by the portable loop.
fn scalar_word(limits: &Limits, rgb: &[u8]) -> u64 {
    let mut bytes = [0u8; 64];
    let n = (rgb.len() / 3).min(64);
    threshold_any(limits, rgb, &mut bytes[..n]);
    bytes[..n]
        .iter()
        .enumerate()
        .fold(0, |w, (i, &b)| w | u64::from(b & 1) << i)
}

/// The same into a byte mask, one byte a pixel: 255 where the colour passes, 0
/// elsewhere (tests, and single rows). Pixels beyond the shorter of the two buffers are
/// not touched.
pub fn threshold_into(rgb: &[u8], thresholds: &ColourThresholds, mask: &mut [u8]) {
    let n = (rgb.len() / 3).min(mask.len());
    let mut bits = BitMask::default();
    threshold_packed(&rgb[..3 * n], n, 1, thresholds, &mut bits);
    let mut bytes = Vec::new();
    bits.unpack_into(&mut bytes);
    mask[..n].copy_from_slice(&bytes);
}

#[inline(always)]
fn threshold_any(limits: &Limits, rgb: &[u8], mask: &mut [u8]) {
    if limits.wraps {
        threshold_with::<true>(limits, rgb, mask);
    } else {
        threshold_with::<false>(limits, rgb, mask);
    }
}

/// The loop, with the band's shape fixed at compile time (one branch less per pixel).
#[inline(always)]
fn threshold_with<const WRAPS: bool>(limits: &Limits, rgb: &[u8], mask: &mut [u8]) {
    let limits = Limits {
        wraps: WRAPS,
        ..*limits
    };
    // Blocks of LANES pixels, deinterleaved into arrays first: a fixed-length loop over
    // arrays is what the compiler turns into vector instructions.
    const LANES: usize = 16;
    let n = (rgb.len() / 3).min(mask.len());
    let (rgb, mask) = (&rgb[..3 * n], &mut mask[..n]);
    let mut blocks = rgb
        .chunks_exact(3 * LANES)
        .zip(mask.chunks_exact_mut(LANES));
    for (px, m) in &mut blocks {
        // As arrays, so that no index below needs a bounds check (which would keep the
        // loop scalar).
        let (Ok(px), Ok(m)) = (
            <&[u8; 3 * LANES]>::try_from(px),
            <&mut [u8; LANES]>::try_from(m),
        ) else {
            continue;
        };
        let (mut r, mut g, mut b) = ([0i32; LANES], [0i32; LANES], [0i32; LANES]);
        for i in 0..LANES {
            r[i] = i32::from(px[3 * i]);
            g[i] = i32::from(px[3 * i + 1]);
            b[i] = i32::from(px[3 * i + 2]);
        }
        for i in 0..LANES {
            m[i] = 0u8.wrapping_sub(u8::from(limits.accepts(r[i], g[i], b[i])));
        }
    }
    let done = n - n % LANES;
    for (px, m) in rgb[3 * done..].chunks_exact(3).zip(&mut mask[done..]) {
        let ok = limits.accepts(i32::from(px[0]), i32::from(px[1]), i32::from(px[2]));
        *m = 0u8.wrapping_sub(u8::from(ok));
    }
}

/// The straightforward floating-point version of the same formula: the test oracle and
/// the threshold benchmark's baseline.
pub mod reference {
    use super::ColourThresholds;

    /// OpenCV's 8-bit HSV in `f64`, rounded halves up, 180 wrapped to 0.
    pub fn hsv_f64(r: u8, g: u8, b: u8) -> (u8, u8, u8) {
        let (r, g, b) = (f64::from(r), f64::from(g), f64::from(b));
        let v = r.max(g).max(b);
        let d = v - r.min(g).min(b);
        let s = if v > 0.0 { 255.0 * d / v } else { 0.0 };
        let mut h = if d == 0.0 {
            0.0
        } else if v == r {
            60.0 * (g - b) / d
        } else if v == g {
            120.0 + 60.0 * (b - r) / d
        } else {
            240.0 + 60.0 * (r - g) / d
        };
        if h < 0.0 {
            h += 360.0;
        }
        let round = |x: f64| (x + 0.5).floor();
        let h = round(h / 2.0) % 180.0;
        (h as u8, round(s) as u8, v as u8)
    }

    /// [`super::threshold_into`] through [`hsv_f64`].
    pub fn threshold_into_f64(rgb: &[u8], thresholds: &ColourThresholds, mask: &mut [u8]) {
        for (px, m) in rgb.chunks_exact(3).zip(mask.iter_mut()) {
            let ok = thresholds.accepts(hsv_f64(px[0], px[1], px[2]));
            *m = if ok { 255 } else { 0 };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_colours_have_opencv_values() {
        assert_eq!(hsv(255, 0, 0), (0, 255, 255));
        assert_eq!(hsv(0, 255, 0), (60, 255, 255));
        assert_eq!(hsv(0, 0, 255), (120, 255, 255));
        assert_eq!(hsv(255, 0, 255), (150, 255, 255));
        assert_eq!(hsv(128, 128, 128), (0, 0, 128));
        assert_eq!(hsv(0, 0, 0), (0, 0, 0));
        // 255·1/2 = 127.5 rounds up.
        assert_eq!(hsv(2, 1, 1).1, 128);
        // H = 359.x° / 2 rounds to 180, which is 0.
        assert_eq!(hsv(255, 0, 1).0, 0);
    }

    #[test]
    fn exact_hsv_equals_the_float_formula_on_every_colour_of_a_fine_grid() {
        for r in (0..=255u8).step_by(3) {
            for g in (0..=255u8).step_by(3) {
                for b in 0..=255u8 {
                    assert_eq!(hsv(r, g, b), reference::hsv_f64(r, g, b), "rgb {r} {g} {b}");
                }
            }
        }
    }

    /// The packed pass (AVX2 where the CPU has it) against the exact formula on all 2²⁴
    /// colours, as one 4096 × 4096 frame, for bands that wrap, do not, are one hue wide
    /// or take every hue, red-only bands (the AVX2 pass's shortcut) of either kind,
    /// with the saturation and value floors at their extremes.
    #[test]
    fn packed_pass_equals_the_exact_formula_on_every_colour_on_both_paths() {
        let side = 4096;
        let rgb: Vec<u8> = (0..1u32 << 24)
            .flat_map(|c| [(c >> 16) as u8, (c >> 8) as u8, c as u8])
            .collect();
        let exact: Vec<(u8, u8, u8)> = rgb.chunks_exact(3).map(|p| hsv(p[0], p[1], p[2])).collect();
        let sets = [
            (170, 10, 120, 70),
            (50, 70, 1, 255),
            (0, 179, 255, 0),
            (0, 0, 0, 0),
            (179, 0, 0, 1),
            (90, 90, 200, 30),
            (0, 179, 0, 0),
            (1, 0, 128, 128),
            (30, 29, 60, 200),
            (0, 10, 100, 50),
            (160, 175, 90, 90),
            (0, 15, 0, 0),
        ];
        let mut bits = BitMask::default();
        for (hue_from, hue_to, sat_min, val_min) in sets {
            let t = ColourThresholds {
                hue_from,
                hue_to,
                sat_min,
                val_min,
            };
            // The CPU's path (AVX2 lanes where it has them) and the portable loop.
            for (path, run) in [
                (
                    "lanes",
                    threshold_packed as fn(&[u8], usize, usize, &ColourThresholds, &mut BitMask),
                ),
                ("portable", threshold_packed_portable),
            ] {
                run(&rgb, side, side, &t, &mut bits);
                let mut wrong = 0usize;
                for (i, &hsv) in exact.iter().enumerate() {
                    wrong += usize::from(bits.get(i % side, i / side) != t.accepts(hsv));
                }
                assert_eq!(wrong, 0, "{path}: {t:?}");
            }
        }
    }

    #[test]
    fn a_non_wrapping_band_and_zero_saturation_threshold_work() {
        let green = ColourThresholds {
            hue_from: 50,
            hue_to: 70,
            sat_min: 0,
            val_min: 0,
        };
        let mut m = [0u8; 3];
        threshold_into(&[0, 200, 0, 200, 0, 0, 90, 90, 90], &green, &mut m);
        assert_eq!(m, [255, 0, 0]);
        let grey_ok = ColourThresholds {
            hue_from: 0,
            ..green
        };
        threshold_into(&[90, 90, 90], &grey_ok, &mut m);
        assert_eq!(m[0], 255, "grey has H 0, S 0");
    }
}
