//! Motion blur: a box filter along each image axis, `radius` px either way, edges
//! held. The smear of a rotating camera is along the image motion; yaw moves the image
//! sideways, pitch up and down.
//!
//! Both passes are written for the cache and the vector unit, not sample by sample
//! along a line: across a row, prefix sums of each channel then one difference per
//! output byte; down the columns, one row of running sums for all 1 920 bytes of a
//! row at once, so every step reads and writes whole rows. Same output as the
//! straightforward running sum per line (the test below).

/// The blur's buffers, kept between frames.
#[derive(Debug, Clone, Default)]
pub struct BlurScratch {
    sums: Vec<u32>,
    rows: Vec<u8>,
}

/// Fixed-point 1/(2r+1), rounded up so that a flat 255 stays 255: one multiply a
/// sample instead of a division.
fn inverse(radius: usize) -> u32 {
    (1u32 << 16).div_ceil(2 * radius as u32 + 1)
}

#[inline(always)]
fn mean(sum: u32, inv: u32) -> u8 {
    ((sum * inv) >> 16).min(255) as u8
}

/// Blur `rgb` (`width` × `height`, 3 bytes a pixel) in place, [horizontal, vertical]
/// radii (0 = not along that axis).
#[inline(always)]
pub fn motion_blur(
    rgb: &mut [u8],
    scratch: &mut BlurScratch,
    width: usize,
    height: usize,
    radius: [usize; 2],
) {
    let [rh, rv] = radius;
    if width == 0 || height == 0 || rgb.len() < 3 * width * height {
        return;
    }
    let rgb = &mut rgb[..3 * width * height];
    if rh > 0 {
        for row in rgb.chunks_exact_mut(3 * width) {
            blur_row(row, &mut scratch.sums, rh);
        }
    }
    if rv > 0 {
        blur_columns(rgb, scratch, 3 * width, rv);
    }
}

/// One row across: `sums[3q + c]` is channel c summed over the first q pixels of the
/// row padded by `r` copies of each end pixel; pixel i's window is then the difference
/// of two of them.
#[inline(always)]
fn blur_row(row: &mut [u8], sums: &mut Vec<u32>, r: usize) {
    let n = row.len() / 3;
    sums.clear();
    sums.reserve(3 * (n + 2 * r + 1));
    // The running sums stay in registers; each padded pixel appends its three.
    let mut acc = [0u32; 3];
    sums.extend_from_slice(&acc);
    let mut push = |px: &[u8]| {
        for (a, &v) in acc.iter_mut().zip(px) {
            *a += u32::from(v);
        }
        sums.extend_from_slice(&acc);
    };
    let (first, last) = (&row[..3], &row[3 * n - 3..3 * n]);
    for _ in 0..r {
        push(first);
    }
    for px in row.chunks_exact(3) {
        push(px);
    }
    for _ in 0..r {
        push(last);
    }
    let inv = inverse(r);
    let span = 3 * (2 * r + 1);
    for ((out, &lo), &hi) in row.iter_mut().zip(&sums[..3 * n]).zip(&sums[span..]) {
        *out = mean(hi - lo, inv);
    }
}

/// Every column at once: a running sum per byte of a row, moved down a row at a time
/// (rows read from a copy, since the output overwrites them).
#[inline(always)]
fn blur_columns(rgb: &mut [u8], scratch: &mut BlurScratch, stride: usize, r: usize) {
    let h = rgb.len() / stride;
    scratch.rows.clear();
    scratch.rows.extend_from_slice(rgb);
    let src = &scratch.rows;
    let row = |y: isize| {
        let y = y.clamp(0, h as isize - 1) as usize;
        &src[y * stride..(y + 1) * stride]
    };
    let sums = &mut scratch.sums;
    sums.clear();
    sums.resize(stride, 0);
    let r = r as isize;
    for y in -r..=r {
        for (s, &v) in sums.iter_mut().zip(row(y)) {
            *s += u32::from(v);
        }
    }
    let inv = inverse(r as usize);
    for (y, out) in rgb.chunks_exact_mut(stride).enumerate() {
        let y = y as isize;
        for (o, &s) in out.iter_mut().zip(sums.iter()) {
            *o = mean(s, inv);
        }
        for ((s, &add), &sub) in sums.iter_mut().zip(row(y + r + 1)).zip(row(y - r)) {
            *s = *s + u32::from(add) - u32::from(sub);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The straightforward running sum along one line of samples.
    fn box_line(src: &[u8], dst: &mut [u8], start: usize, stride: usize, n: usize, r: usize) {
        let at = |i: isize| u32::from(src[start + i.clamp(0, n as isize - 1) as usize * stride]);
        let ri = r as isize;
        let mut sum: u32 = (-ri..=ri).map(at).sum();
        for i in 0..n as isize {
            dst[start + i as usize * stride] = mean(sum, inverse(r));
            sum = sum + at(i + ri + 1) - at(i - ri);
        }
    }

    fn naive(rgb: &[u8], w: usize, h: usize, [rh, rv]: [usize; 2]) -> Vec<u8> {
        let mut out = rgb.to_vec();
        if rh > 0 {
            let src = out.clone();
            for row in 0..h {
                for ch in 0..3 {
                    box_line(&src, &mut out, row * w * 3 + ch, 3, w, rh);
                }
            }
        }
        if rv > 0 {
            let src = out.clone();
            for col in 0..w {
                for ch in 0..3 {
                    box_line(&src, &mut out, col * 3 + ch, w * 3, h, rv);
                }
            }
        }
        out
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        #[test]
        fn equals_the_running_sum_along_each_line(
            w in 1usize..40, h in 1usize..30, rh in 0usize..12, rv in 0usize..12, seed: u64,
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let rgb: Vec<u8> = (0..3 * w * h).map(|_| rng.random()).collect();
            let mut fast = rgb.clone();
            motion_blur(&mut fast, &mut BlurScratch::default(), w, h, [rh, rv]);
            prop_assert_eq!(fast, naive(&rgb, w, h, [rh, rv]));
        }
    }

    #[test]
    fn a_flat_frame_stays_flat() {
        let mut rgb = vec![255u8; 3 * 64 * 48];
        motion_blur(&mut rgb, &mut BlurScratch::default(), 64, 48, [7, 3]);
        assert!(rgb.iter().all(|&v| v == 255));
    }
}
