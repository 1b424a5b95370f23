//! Binary opening and closing with a 3×3 square, on a mask packed 64 pixels a word.
//!
//! A 3×3 square is separable: the minimum (erosion) or maximum (dilation) over three
//! columns, then over three rows. Packed, a row's three-column step is two shifts and
//! two ANDs (or ORs) per 64 pixels. As in OpenCV's `erode`/`dilate` with their default
//! border, pixels outside the frame never change the result: they count as set for an
//! erosion and as clear for a dilation.

/// A binary mask, row-major, bit `c % 64` of word `c / 64` of a row is column `c`.
/// Padding bits beyond the width are always clear.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct BitMask {
    width: usize,
    height: usize,
    words_per_row: usize,
    bits: Vec<u64>,
}

impl BitMask {
    /// Resize for a `width` × `height` mask (allocates only when it grows).
    pub fn reset(&mut self, width: usize, height: usize) {
        self.width = width;
        self.height = height;
        self.words_per_row = width.div_ceil(64);
        self.bits.clear();
        self.bits.resize(self.words_per_row * height, 0);
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    /// One row's words.
    pub fn row(&self, row: usize) -> &[u64] {
        &self.bits[row * self.words_per_row..(row + 1) * self.words_per_row]
    }

    /// Become a copy of `other`, reusing this mask's memory.
    pub fn copy_from(&mut self, other: &BitMask) {
        self.width = other.width;
        self.height = other.height;
        self.words_per_row = other.words_per_row;
        self.bits.clone_from(&other.bits);
    }

    /// One row's words, to write.
    pub fn row_mut(&mut self, row: usize) -> &mut [u64] {
        &mut self.bits[row * self.words_per_row..(row + 1) * self.words_per_row]
    }

    pub fn get(&self, col: usize, row: usize) -> bool {
        self.row(row)[col / 64] >> (col % 64) & 1 == 1
    }

    /// Pack a byte mask (non-zero = set) of `width` × `height`.
    pub fn pack_from(&mut self, mask: &[u8], width: usize, height: usize) {
        self.reset(width, height);
        if width == 0 {
            return;
        }
        for (row_bytes, row_words) in mask
            .chunks_exact(width)
            .zip(self.bits.chunks_exact_mut(self.words_per_row))
        {
            for (chunk, word) in row_bytes.chunks(64).zip(row_words.iter_mut()) {
                *word = pack_word(chunk);
            }
        }
    }

    /// Unpack into a byte mask, 255 where set.
    pub fn unpack_into(&self, out: &mut Vec<u8>) {
        out.clear();
        out.resize(self.width * self.height, 0);
        if self.width == 0 {
            return;
        }
        for (row_bytes, row_words) in out
            .chunks_exact_mut(self.width)
            .zip(self.bits.chunks_exact(self.words_per_row))
        {
            for (chunk, &word) in row_bytes.chunks_mut(64).zip(row_words) {
                for (i, bytes) in chunk.chunks_mut(8).enumerate() {
                    let spread = spread_byte((word >> (8 * i)) as u8).to_le_bytes();
                    bytes.copy_from_slice(&spread[..bytes.len()]);
                }
            }
        }
    }

    /// Set bits in the last word of a row that lie inside the frame.
    fn last_word_mask(&self) -> u64 {
        match self.width % 64 {
            0 => u64::MAX,
            n => (1u64 << n) - 1,
        }
    }
}

/// Up to 64 mask bytes (non-zero = set) → one word, eight bytes at a time.
#[inline(always)]
fn pack_word(chunk: &[u8]) -> u64 {
    let mut w = 0u64;
    let mut eights = chunk.chunks_exact(8);
    for (i, eight) in (&mut eights).enumerate() {
        let mut b = [0u8; 8];
        b.copy_from_slice(eight);
        w |= u64::from(gather_byte(u64::from_le_bytes(b))) << (8 * i);
    }
    let done = chunk.len() - eights.remainder().len();
    for (i, &b) in eights.remainder().iter().enumerate() {
        w |= u64::from(b != 0) << (done + i);
    }
    w
}

/// Eight bytes, each 0 or not → eight bits (byte k → bit k).
#[inline(always)]
fn gather_byte(x: u64) -> u8 {
    // Any set bit of a byte → its low bit: OR the byte's bits down.
    let x = x | (x >> 4);
    let x = x | (x >> 2);
    let x = (x | (x >> 1)) & 0x0101_0101_0101_0101;
    // Byte k's low bit lands in bit 56 + k.
    (x.wrapping_mul(0x0102_0408_1020_4080) >> 56) as u8
}

/// Eight bits → eight bytes, 255 where set (bit k → byte k).
#[inline(always)]
fn spread_byte(b: u8) -> u64 {
    SPREAD[usize::from(b)]
}

const SPREAD: [u64; 256] = {
    let mut t = [0u64; 256];
    let mut b = 0;
    while b < 256 {
        let mut k = 0;
        while k < 8 {
            if b >> k & 1 == 1 {
                t[b] |= 0xff << (8 * k);
            }
            k += 1;
        }
        b += 1;
    }
    t
};

/// Scratch for [`open_close`]: one intermediate mask, reused every frame.
#[derive(Debug, Clone, Default)]
pub struct Morphology {
    rows: BitMask,
}

/// Erosion and dilation, as a compile-time choice so that each inner loop is one
/// straight run of ANDs or ORs.
const ERODE: bool = true;
const DILATE: bool = false;

impl Morphology {
    /// Opening (erode, dilate) then closing (dilate, erode), each 3×3, in place.
    pub fn open_close(&mut self, mask: &mut BitMask) {
        self.apply::<ERODE>(mask);
        self.apply::<DILATE>(mask);
        self.apply::<DILATE>(mask);
        self.apply::<ERODE>(mask);
    }

    /// Opening alone (for tests and the benchmark's comparison with imageproc).
    pub fn open(&mut self, mask: &mut BitMask) {
        self.apply::<ERODE>(mask);
        self.apply::<DILATE>(mask);
    }

    /// Closing alone.
    pub fn close(&mut self, mask: &mut BitMask) {
        self.apply::<DILATE>(mask);
        self.apply::<ERODE>(mask);
    }

    fn apply<const E: bool>(&mut self, mask: &mut BitMask) {
        let (w, h) = (mask.words_per_row, mask.height);
        if w == 0 || h == 0 {
            return;
        }
        self.rows.reset(mask.width, h);
        let last = mask.last_word_mask();
        // Outside the frame: set for an erosion, clear for a dilation.
        let outside = if E { u64::MAX } else { 0 };
        let pad = !last & outside;
        let op3 = |a: u64, b: u64, c: u64| if E { a & b & c } else { a | b | c };
        // Three columns. Padding bits count as outside, and are cleared again after.
        for (src, dst) in mask
            .bits
            .chunks_exact(w)
            .zip(self.rows.bits.chunks_exact_mut(w))
        {
            let mut before = outside;
            for i in 0..w {
                let x = src[i] | if i + 1 == w { pad } else { 0 };
                let after = if i + 1 == w { outside } else { src[i + 1] };
                // Bit c of `left` is column c − 1, of `right` column c + 1 (the next
                // word's padding, if any, only reaches its own bit 0 → this bit 63,
                // which is inside the frame).
                let left = (x << 1) | (before >> 63);
                let right = (x >> 1) | (after << 63);
                dst[i] = op3(x, left, right);
                before = x;
            }
            dst[w - 1] &= last;
        }
        // Three rows, back into `mask`: the first and last rows see outside beyond the
        // frame; every other row is one straight pass over three row slices.
        let rows = &self.rows.bits;
        let out = &mut mask.bits;
        if h == 1 {
            for (o, &m) in out.iter_mut().zip(rows.iter()) {
                *o = op3(outside, m, outside);
            }
            return;
        }
        for i in 0..w {
            out[i] = op3(outside, rows[i], rows[w + i]);
            let l = (h - 1) * w + i;
            out[l] = op3(rows[l - w], rows[l], outside);
        }
        for ((o, up), (mid, down)) in out[w..(h - 1) * w]
            .iter_mut()
            .zip(&rows[..(h - 2) * w])
            .zip(rows[w..(h - 1) * w].iter().zip(&rows[2 * w..]))
        {
            *o = op3(*up, *mid, *down);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Straightforward 3×3 min/max on bytes, outside pixels neutral.
    fn naive(mask: &[u8], w: usize, h: usize, erode: bool) -> Vec<u8> {
        let mut out = vec![0; w * h];
        for r in 0..h {
            for c in 0..w {
                let mut acc = erode;
                for dr in -1i64..=1 {
                    for dc in -1i64..=1 {
                        let (rr, cc) = (r as i64 + dr, c as i64 + dc);
                        if rr < 0 || cc < 0 || rr >= h as i64 || cc >= w as i64 {
                            continue;
                        }
                        let v = mask[rr as usize * w + cc as usize] != 0;
                        acc = if erode { acc && v } else { acc || v };
                    }
                }
                out[r * w + c] = if acc { 255 } else { 0 };
            }
        }
        out
    }

    #[test]
    fn packed_open_close_equals_the_byte_version_on_odd_sizes() {
        let mut state = 12345u64;
        for &(w, h) in &[(1, 1), (63, 5), (64, 3), (65, 7), (130, 9), (640, 4)] {
            let bytes: Vec<u8> = (0..w * h)
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    if state >> 61 < 5 { 255 } else { 0 }
                })
                .collect();
            let mut expect = naive(&bytes, w, h, true);
            for erode in [false, false, true] {
                expect = naive(&expect, w, h, erode);
            }
            let mut m = BitMask::default();
            m.pack_from(&bytes, w, h);
            Morphology::default().open_close(&mut m);
            let mut got = Vec::new();
            m.unpack_into(&mut got);
            assert_eq!(got, expect, "{w}×{h}");
        }
    }
}
