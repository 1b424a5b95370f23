//! The threshold pass on AVX2 CPUs: 16 pixels a step in 16-bit lanes, 64 to a mask
//! word, with the same exact integer comparisons as the portable loop in [`super::hsv`].
//!
//! Two rearrangements keep every product inside an i16 lane:
//! - Hue. With d = max − min and the hue numerator p = 60·num (|p| ≤ 60d), the test
//!   "H rounds to at least a" is p ≥ (2a − 1 − 2·base)·d, where base is the sector's
//!   start (0 or 180 for a red maximum, 60 green, 120 blue). Because |p| ≤ 60d, a
//!   coefficient beyond ±61 decides the same as ±61, so the eight coefficients (two
//!   bounds, four sectors) are clamped there once per frame and their products stay
//!   within ±15 555. A red maximum takes base 180 only when p < −d: that is where
//!   OpenCV's rounded hue does not wrap from 180 back to 0.
//! - Saturation. 510·d ≥ (2s − 1)·v, which needs 17 bits, is the same test as
//!   255·d + ⌊v/2⌋ ≥ s·v, both sides below 2¹⁶, compared as unsigned 16-bit lanes.

use std::arch::x86_64::{
    __m128i, __m256i, _mm_loadu_si128, _mm_or_si128, _mm_shuffle_epi8, _mm256_add_epi16,
    _mm256_and_si256, _mm256_andnot_si256, _mm256_blendv_epi8, _mm256_cmpeq_epi16,
    _mm256_cmpgt_epi16, _mm256_cvtepu8_epi16, _mm256_max_epi16, _mm256_max_epu16, _mm256_min_epi16,
    _mm256_movemask_epi8, _mm256_mullo_epi16, _mm256_packs_epi16, _mm256_permute4x64_epi64,
    _mm256_set1_epi16, _mm256_setzero_si256, _mm256_srli_epi16, _mm256_sub_epi16, _mm256_xor_si256,
};

/// The comparison constants of one threshold set for this pass, worked out once.
#[derive(Debug, Clone, Copy)]
pub struct SectorLimits {
    /// Hue coefficients, clamped to ±61, for the sectors in the order red (base 0),
    /// red (base 180), green, blue: in band from below iff p ≥ lo·d, from above iff
    /// p < hi·d.
    lo: [i16; 4],
    hi: [i16; 4],
    wraps: bool,
    /// No hue of the green and blue sectors (H 30 … 150) is in the band, as for the
    /// red target: only a red maximum can pass, and the pass skips the other sectors'
    /// arithmetic (a quarter of its instructions).
    red_only: bool,
    /// Grey pixels (d = 0) have H = 0.
    zero_hue_in_band: bool,
    sat_min: i16,
    val_min: i16,
}

impl SectorLimits {
    pub fn new(hue_from: u8, hue_to: u8, sat_min: u8, val_min: u8) -> SectorLimits {
        const BASES: [i32; 4] = [0, 180, 60, 120];
        let coefficient = |k: i32, base: i32| (k - 2 * base).clamp(-61, 61) as i16;
        let (k_lo, k_hi) = (2 * i32::from(hue_from) - 1, 2 * i32::from(hue_to) + 1);
        let wraps = hue_from > hue_to;
        let (lo, hi) = (
            BASES.map(|b| coefficient(k_lo, b)),
            BASES.map(|b| coefficient(k_hi, b)),
        );
        // With |p| ≤ 60d, p ≥ 61d never holds and neither does p < −60d: a sector
        // is out of a band that wraps when both tests fail, of one that does not when
        // either does.
        let never_lo = |s: usize| lo[s] == 61;
        let never_hi = |s: usize| hi[s] <= -60;
        let outside = |s: usize| {
            if wraps {
                never_lo(s) && never_hi(s)
            } else {
                never_lo(s) || never_hi(s)
            }
        };
        SectorLimits {
            lo,
            hi,
            wraps,
            red_only: outside(2) && outside(3),
            zero_hue_in_band: if wraps {
                true // the band runs through 179 → 0
            } else {
                hue_from == 0
            },
            sat_min: i16::from(sat_min),
            val_min: i16::from(val_min),
        }
    }
}

/// The byte shuffles that gather channel `channel` of 16 interleaved RGB pixels from
/// the 16-byte chunk `chunk` of their 48 bytes (0x80 clears a byte).
const fn gather(channel: usize, chunk: usize) -> [u8; 16] {
    let mut m = [0x80u8; 16];
    let mut j = 0;
    while j < 16 {
        let at = 3 * j + channel;
        if at >= 16 * chunk && at < 16 * (chunk + 1) {
            m[j] = (at - 16 * chunk) as u8;
        }
        j += 1;
    }
    m
}

const GATHER: [[[u8; 16]; 3]; 3] = {
    let mut g = [[[0u8; 16]; 3]; 3];
    let mut c = 0;
    while c < 3 {
        let mut k = 0;
        while k < 3 {
            g[c][k] = gather(c, k);
            k += 1;
        }
        c += 1;
    }
    g
};

/// The constants as vectors.
#[derive(Clone, Copy)]
struct Lanes {
    gather: [[__m128i; 3]; 3],
    lo: [__m256i; 4],
    hi: [__m256i; 4],
    sixty: __m256i,
    full_scale: __m256i,
    sat_min: __m256i,
    val_floor: __m256i,
    grey_in_band: __m256i,
    grey_saturated: __m256i,
    ones: __m256i,
    wraps: bool,
    red_only: bool,
}

#[target_feature(enable = "avx2")]
fn lanes(l: &SectorLimits) -> Lanes {
    let all = |b: bool| _mm256_set1_epi16(if b { -1 } else { 0 });
    Lanes {
        // SAFETY: each table row is 16 bytes; an unaligned load.
        gather: GATHER.map(|c| c.map(|m| unsafe { _mm_loadu_si128(m.as_ptr().cast()) })),
        lo: l.lo.map(|c| _mm256_set1_epi16(c)),
        hi: l.hi.map(|c| _mm256_set1_epi16(c)),
        sixty: _mm256_set1_epi16(60),
        full_scale: _mm256_set1_epi16(255),
        sat_min: _mm256_set1_epi16(l.sat_min),
        val_floor: _mm256_set1_epi16(l.val_min - 1),
        grey_in_band: all(l.zero_hue_in_band),
        // A grey pixel has S = 0: it passes only a zero saturation threshold.
        grey_saturated: all(l.sat_min == 0),
        ones: all(true),
        wraps: l.wraps,
        red_only: l.red_only,
    }
}

/// One channel of 16 pixels from their three 16-byte chunks, widened to 16 bits.
#[target_feature(enable = "avx2")]
fn channel(x: [__m128i; 3], m: [__m128i; 3]) -> __m256i {
    let a = _mm_or_si128(_mm_shuffle_epi8(x[0], m[0]), _mm_shuffle_epi8(x[1], m[1]));
    _mm256_cvtepu8_epi16(_mm_or_si128(a, _mm_shuffle_epi8(x[2], m[2])))
}

/// 16 pixels (48 bytes) → a lane of all ones where the colour passes. `RED_ONLY`: the
/// band holds no green or blue sector hue ([`SectorLimits::red_only`]).
#[target_feature(enable = "avx2")]
fn accepts16<const RED_ONLY: bool>(px: &[u8; 48], k: &Lanes) -> __m256i {
    let p = px.as_ptr();
    // SAFETY: `px` holds 48 bytes; three unaligned 16-byte loads inside it.
    let x = unsafe {
        [
            _mm_loadu_si128(p.cast()),
            _mm_loadu_si128(p.add(16).cast()),
            _mm_loadu_si128(p.add(32).cast()),
        ]
    };
    let (r, g, b) = (
        channel(x, k.gather[0]),
        channel(x, k.gather[1]),
        channel(x, k.gather[2]),
    );
    let v = _mm256_max_epi16(_mm256_max_epi16(r, g), b);
    let d = _mm256_sub_epi16(v, _mm256_min_epi16(_mm256_min_epi16(r, g), b));
    // The largest channel picks the sector, red first on ties (as OpenCV).
    let is_r = _mm256_cmpeq_epi16(v, r);
    let (p, is_g) = if RED_ONLY {
        (_mm256_mullo_epi16(_mm256_sub_epi16(g, b), k.sixty), None)
    } else {
        let is_g = _mm256_andnot_si256(is_r, _mm256_cmpeq_epi16(v, g));
        let num = _mm256_blendv_epi8(
            _mm256_blendv_epi8(_mm256_sub_epi16(r, g), _mm256_sub_epi16(b, r), is_g),
            _mm256_sub_epi16(g, b),
            is_r,
        );
        (_mm256_mullo_epi16(num, k.sixty), Some(is_g))
    };
    let red_from_180 = _mm256_cmpgt_epi16(_mm256_sub_epi16(_mm256_setzero_si256(), d), p);
    let pick = |c: &[__m256i; 4]| {
        let red = _mm256_blendv_epi8(c[0], c[1], red_from_180);
        match is_g {
            Some(is_g) => _mm256_blendv_epi8(_mm256_blendv_epi8(c[3], c[2], is_g), red, is_r),
            None => red,
        }
    };
    let below_lo = _mm256_cmpgt_epi16(_mm256_mullo_epi16(pick(&k.lo), d), p);
    let below_hi = _mm256_cmpgt_epi16(_mm256_mullo_epi16(pick(&k.hi), d), p);
    let in_band = if k.wraps {
        // p ≥ lo·d or p < hi·d
        _mm256_xor_si256(_mm256_andnot_si256(below_hi, below_lo), k.ones)
    } else {
        _mm256_andnot_si256(below_lo, below_hi)
    };
    // Red-only: a green or blue maximum is out of the band whatever its p.
    let in_band = if RED_ONLY {
        _mm256_and_si256(in_band, is_r)
    } else {
        in_band
    };
    let grey = _mm256_cmpeq_epi16(d, _mm256_setzero_si256());
    let hue = _mm256_blendv_epi8(in_band, k.grey_in_band, grey);
    let lhs = _mm256_add_epi16(
        _mm256_mullo_epi16(d, k.full_scale),
        _mm256_srli_epi16::<1>(v),
    );
    let rhs = _mm256_mullo_epi16(v, k.sat_min);
    let sat_test = _mm256_cmpeq_epi16(_mm256_max_epu16(lhs, rhs), lhs);
    let sat = _mm256_blendv_epi8(sat_test, k.grey_saturated, grey);
    let val = _mm256_cmpgt_epi16(v, k.val_floor);
    _mm256_and_si256(_mm256_and_si256(hue, sat), val)
}

/// 32 pixels (96 bytes) → 32 mask bits, pixel i → bit i.
#[target_feature(enable = "avx2")]
fn bits32<const RED_ONLY: bool>(px: &[u8; 96], k: &Lanes) -> u32 {
    let (a, b) = px.split_at(48);
    let (Ok(a), Ok(b)) = (<&[u8; 48]>::try_from(a), <&[u8; 48]>::try_from(b)) else {
        return 0; // unreachable: 96 = 48 + 48
    };
    // packs interleaves the 128-bit halves: a0–7 b0–7 | a8–15 b8–15; the permute puts
    // them back in pixel order before one bit is taken per byte.
    let bytes = _mm256_packs_epi16(accepts16::<RED_ONLY>(a, k), accepts16::<RED_ONLY>(b, k));
    _mm256_movemask_epi8(_mm256_permute4x64_epi64::<0b11_01_10_00>(bytes)) as u32
}

/// Threshold whole 64-pixel words: `rgb` holds `192 · words.len()` bytes (extra bytes
/// are ignored); bit i of a word is its i-th pixel.
///
/// # Safety
///
/// The CPU must have AVX2, nothing else. Code compiled for AVX2 (the multiversioned
/// dispatcher in [`super::hsv`]) calls it without `unsafe`: the compiler knows.
#[target_feature(enable = "avx2")]
pub fn threshold_words(limits: &SectorLimits, rgb: &[u8], words: &mut [u64]) {
    let k = lanes(limits);
    if k.red_only {
        words_with::<true>(&k, rgb, words);
    } else {
        words_with::<false>(&k, rgb, words);
    }
}

#[target_feature(enable = "avx2")]
fn words_with<const RED_ONLY: bool>(k: &Lanes, rgb: &[u8], words: &mut [u64]) {
    for (px, word) in rgb.chunks_exact(192).zip(words.iter_mut()) {
        let (a, b) = px.split_at(96);
        let (Ok(a), Ok(b)) = (<&[u8; 96]>::try_from(a), <&[u8; 96]>::try_from(b)) else {
            continue; // unreachable: 192 = 96 + 96
        };
        *word = u64::from(bits32::<RED_ONLY>(a, k)) | u64::from(bits32::<RED_ONLY>(b, k)) << 32;
    }
}
