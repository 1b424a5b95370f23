//! Painted Kinect frames for the vision tests and benchmark: a red sphere ray-traced
//! through the pinhole (true planar depth on its surface) over a cluttered, noisy
//! background with orange (H ≈ 15) and magenta (H ≈ 160) patches.

#![allow(dead_code)]

use hexa_sim::hal::{CAMERA_CX, CAMERA_CY, FRAME_HEIGHT, FRAME_WIDTH, RgbdFrame, camera_fx, camera_fy};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A sphere in the camera frame (x forward, y right, z down), m.
#[derive(Debug, Clone, Copy)]
pub struct Ball {
    pub centre: [f64; 3],
    pub radius: f64,
    pub rgb: [u8; 3],
}

impl Ball {
    /// The 0.20 m red target.
    pub fn red(centre: [f64; 3]) -> Ball {
        Ball {
            centre,
            radius: 0.10,
            rgb: [220, 25, 30],
        }
    }

    /// Where the centre projects, px.
    pub fn pixel(&self) -> (f64, f64) {
        let [x, y, z] = self.centre;
        (CAMERA_CX + camera_fx() * y / x, CAMERA_CY + camera_fy() * z / x)
    }

    pub fn range(&self) -> f64 {
        let [x, y, z] = self.centre;
        (x * x + y * y + z * z).sqrt()
    }

    /// Planar depth (along x) where the ray through pixel (col, row) first meets it.
    fn hit(&self, col: usize, row: usize) -> Option<f64> {
        let d = [
            1.0,
            (col as f64 + 0.5 - CAMERA_CX) / camera_fx(),
            (row as f64 + 0.5 - CAMERA_CY) / camera_fy(),
        ];
        let c = self.centre;
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let dc = d[0] * c[0] + d[1] * c[1] + d[2] * c[2];
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        let disc = dc * dc - dd * (cc - self.radius * self.radius);
        (disc >= 0.0).then(|| (dc - disc.sqrt()) / dd)
    }
}

/// The background: a wall at 3.5 m with grey texture, patches of distractor colour.
pub fn background(seed: u64) -> RgbdFrame {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut f = RgbdFrame::blank(FRAME_WIDTH, FRAME_HEIGHT);
    for row in 0..FRAME_HEIGHT {
        for col in 0..FRAME_WIDTH {
            let i = row * FRAME_WIDTH + col;
            let base = 90 + ((col / 40 + row / 30) % 4) as i32 * 25;
            for k in 0..3 {
                f.rgb[3 * i + k] = (base + rng.random_range(-12..=12)).clamp(0, 255) as u8;
            }
            f.depth_mm[i] = rng.random_range(3460..=3540);
        }
    }
    // Orange (H ≈ 15) and magenta (H ≈ 160): near red, outside the band.
    for (c0, r0, w, h, rgb) in [
        (20, 300, 120, 90, [240, 120, 20]),
        (480, 40, 100, 140, [230, 30, 190]),
        (300, 380, 90, 70, [240, 120, 20]),
        (560, 330, 70, 110, [230, 30, 190]),
    ] {
        paint_rect(&mut f, c0, r0, w, h, rgb, &mut rng);
    }
    f
}

/// A filled rectangle of `rgb` with ±10 noise, on the wall.
pub fn paint_rect(
    f: &mut RgbdFrame,
    c0: usize,
    r0: usize,
    w: usize,
    h: usize,
    rgb: [u8; 3],
    rng: &mut ChaCha8Rng,
) {
    for row in r0..(r0 + h).min(FRAME_HEIGHT) {
        for col in c0..(c0 + w).min(FRAME_WIDTH) {
            let i = row * FRAME_WIDTH + col;
            for k in 0..3 {
                f.rgb[3 * i + k] = (i32::from(rgb[k]) + rng.random_range(-10..=10)).clamp(0, 255) as u8;
            }
        }
    }
}

/// Paint a ball: shaded colour with noise, its planar depth in mm with noise of
/// `depth_noise_frac` (σ ≈ this fraction, uniform), readings out of range dropped to 0.
pub fn paint_ball(f: &mut RgbdFrame, ball: &Ball, depth_noise_frac: f64, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for row in 0..FRAME_HEIGHT {
        for col in 0..FRAME_WIDTH {
            let Some(planar) = ball.hit(col, row) else {
                continue;
            };
            let i = row * FRAME_WIDTH + col;
            // Darker towards the rim, never below the V threshold.
            let shade = 0.75 + 0.25 * rng.random::<f64>();
            for k in 0..3 {
                f.rgb[3 * i + k] = (f64::from(ball.rgb[k]) * shade) as u8;
            }
            let noise = 1.0 + depth_noise_frac * 1.732 * rng.random_range(-1.0..=1.0);
            let mm = (planar * noise * 1000.0).round();
            f.depth_mm[i] = if (800.0..=4000.0).contains(&mm) { mm as u16 } else { 0 };
        }
    }
}

/// The standard test scene: background plus the red target.
pub fn scene(ball: &Ball, seed: u64) -> RgbdFrame {
    let mut f = background(seed);
    paint_ball(&mut f, ball, 0.015, seed + 1);
    f
}
