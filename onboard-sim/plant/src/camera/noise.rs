//! Sensor noise from seeded tables, drawn once: each frame reads them from a random
//! offset, so a frame costs two RNG draws, not one per pixel. Then the Kinect's depth
//! semantics: noise proportional to range, holes, 0 outside 0.8–4.0 m.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::hal::{DEPTH_MAX_MM, DEPTH_MIN_MM};

/// How far a frame's reading can be shifted into the tables, pixels (≈6 rows).
pub const SLACK_PX: usize = 4096;

/// Marks a depth hole in the depth table.
const HOLE: i16 = i16::MIN;

/// Depth noise is stored as a fraction of the range in units of 2⁻¹⁶ (σ = 1.5 % is
/// 983; a draw clipped at ±32767 is ±33 σ).
const DEPTH_Q: f64 = 65536.0;

#[derive(Debug, Clone)]
pub struct NoiseTables {
    seed: u64,
    pixels: usize,
    /// RGB noise per byte, levels; empty when there is none.
    rgb: Vec<i8>,
    rgb_sigma_levels: f64,
    /// Depth noise per pixel (fraction × 2¹⁵) or [`HOLE`].
    depth: Vec<i16>,
}

impl NoiseTables {
    /// `rgb_sigma_levels`: RGB σ in 8-bit levels (clipped at ±127 per draw).
    pub fn new(
        seed: u64,
        width: usize,
        height: usize,
        rgb_sigma_levels: f64,
        depth_frac: f64,
        hole_fraction: f64,
    ) -> NoiseTables {
        let pixels = width * height;
        let n = pixels + SLACK_PX;
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xDE97_4000);
        let mut depth: Vec<i16> = (0..n)
            .map(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                (z * depth_frac * DEPTH_Q).round().clamp(-32767.0, 32767.0) as i16
            })
            .collect();
        // Holes come in small blobs (radius 0–2 px, mean area ≈ 6 px), as the Kinect
        // loses a patch of speckle, not single pixels.
        let blobs = (hole_fraction * n as f64 / 6.0).round() as usize;
        for _ in 0..blobs {
            let centre = rng.random_range(0..n) as isize;
            let r = rng.random_range(0..=2i32) as isize;
            for dy in -r..=r {
                for dx in -r..=r {
                    if dx * dx + dy * dy <= r * r {
                        let i = centre + dy * width as isize + dx;
                        if let Some(d) = usize::try_from(i).ok().and_then(|i| depth.get_mut(i)) {
                            *d = HOLE;
                        }
                    }
                }
            }
        }
        let mut t = NoiseTables {
            seed,
            pixels,
            rgb: Vec::new(),
            rgb_sigma_levels: f64::NAN,
            depth,
        };
        t.set_rgb_sigma(rgb_sigma_levels);
        t
    }

    /// Redraw the RGB table for another σ (the `camera-noise` fault); a no-op if it is
    /// the current one. Seeded by the σ too, so the same history gives the same bytes.
    pub fn set_rgb_sigma(&mut self, sigma_levels: f64) {
        if sigma_levels.to_bits() == self.rgb_sigma_levels.to_bits() {
            return;
        }
        self.rgb_sigma_levels = sigma_levels;
        self.rgb.clear();
        if sigma_levels > 0.0 {
            let mut rng =
                ChaCha8Rng::seed_from_u64(self.seed ^ 0x0C01_0057 ^ sigma_levels.to_bits());
            let n = 3 * (self.pixels + SLACK_PX);
            self.rgb.extend((0..n).map(|_| {
                let z: f64 = StandardNormal.sample(&mut rng);
                (z * sigma_levels).round().clamp(-127.0, 127.0) as i8
            }));
        }
    }

    /// Add RGB noise in place, reading the table from pixel `offset`.
    #[inline(always)]
    pub fn apply_rgb(&self, rgb: &mut [u8], offset: usize) {
        if self.rgb.is_empty() {
            return;
        }
        let start = 3 * offset.min(SLACK_PX);
        // u8 + i8 clamped to 0 … 255 is, offset by 128, a saturating i8 addition:
        // one vector instruction for 32 bytes.
        for (px, &n) in rgb.iter_mut().zip(&self.rgb[start..]) {
            *px = ((*px ^ 0x80) as i8).saturating_add(n) as u8 ^ 0x80;
        }
    }

    /// The depth the Kinect reports from the true planar depth `z_mm`: noise ∝ range,
    /// holes from the table (read from pixel `offset`), no reading on either side of a
    /// step of more than 1/16 of the range (`edge_holes`), 0 outside the range.
    #[inline(always)]
    pub fn apply_depth(
        &self,
        z_mm: &[u16],
        width: usize,
        offset: usize,
        edge_holes: bool,
        out: &mut [u16],
    ) {
        let table = &self.depth[offset.min(SLACK_PX)..];
        for ((z, o), q) in z_mm
            .chunks_exact(width)
            .zip(out.chunks_exact_mut(width))
            .zip(table.chunks_exact(width))
        {
            let n = width;
            if n < 3 {
                for c in 0..n {
                    o[c] = reading(z[c], z[c], z[c], q[c], edge_holes);
                }
                continue;
            }
            // The interior as straight slices, so that the loop vectorises.
            for ((((o, &zc), &zl), &zr), &q) in o[1..n - 1]
                .iter_mut()
                .zip(&z[1..n - 1])
                .zip(&z[..n - 2])
                .zip(&z[2..])
                .zip(&q[1..n - 1])
            {
                *o = reading(zc, zl, zr, q, edge_holes);
            }
            o[0] = reading(z[0], z[0], z[1], q[0], edge_holes);
            o[n - 1] = reading(z[n - 1], z[n - 2], z[n - 1], q[n - 1], edge_holes);
        }
    }
}

/// One depth reading from the true depth `z` (mm), its neighbours and its table entry.
#[inline(always)]
fn reading(z: u16, left: u16, right: u16, q: i16, edge_holes: bool) -> u16 {
    let step = z >> 4;
    let edge = edge_holes & ((z.abs_diff(left) > step) | (z.abs_diff(right) > step));
    // Beyond 32.7 m the reading is out of range either way: 16-bit signed arithmetic
    // (a multiply-high a lane) is enough.
    let zc = z.min(i16::MAX as u16) as i16;
    let noisy = zc.wrapping_add(((i32::from(zc) * i32::from(q)) >> 16) as i16);
    let valid =
        !edge & (q != HOLE) & (noisy >= DEPTH_MIN_MM as i16) & (noisy <= DEPTH_MAX_MM as i16);
    if valid { noisy as u16 } else { 0 }
}
