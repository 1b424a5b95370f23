//! The baseline the renderer is measured against (`benches/camera.rs`) and checked
//! against (`tests/camera.rs`): the same resolved scene, ray-cast the straightforward
//! way — a ray per pixel tested against every surface with divisions, a normal draw per
//! channel and per depth reading. Bench and test support only.

use hexa_sim::hal::{
    self, CAMERA_CX, CAMERA_CY, DEPTH_MAX_MM, DEPTH_MIN_MM, FRAME_HEIGHT, FRAME_WIDTH, RgbdFrame,
};
use hexa_sim::plant::camera::{CameraPose, NEAR_M, ResolvedBox, ResolvedSphere, Scene};
use nalgebra::Vector3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Sensor noise of the baseline: σ in RGB levels, depth σ as a fraction, hole odds.
pub struct NaiveNoise {
    pub rgb_sigma_levels: f64,
    pub depth_frac: f64,
    pub hole_fraction: f64,
}

/// Nearest hit along `d` (world frame, body-x component 1): planar depth and colour.
fn hit_box_inside(p: &Vector3<f64>, d: &Vector3<f64>, b: &ResolvedBox) -> (f64, usize) {
    let mut best = (f64::INFINITY, 0);
    for k in 0..3 {
        for (f, bound) in [(2 * k, b.min[k]), (2 * k + 1, b.max[k])] {
            let t = (bound - p[k]) / d[k];
            if t > 0.0 && t < best.0 {
                best = (t, f);
            }
        }
    }
    best
}

fn hit_box_outside(p: &Vector3<f64>, d: &Vector3<f64>, b: &ResolvedBox) -> Option<(f64, usize)> {
    let (mut t_in, mut t_out, mut face) = (f64::NEG_INFINITY, f64::INFINITY, 0);
    for k in 0..3 {
        let (t0, t1) = ((b.min[k] - p[k]) / d[k], (b.max[k] - p[k]) / d[k]);
        let (near, far, f) = if t0 < t1 {
            (t0, t1, 2 * k)
        } else {
            (t1, t0, 2 * k + 1)
        };
        if near > t_in {
            (t_in, face) = (near, f);
        }
        t_out = t_out.min(far);
    }
    (t_in < t_out && t_in > NEAR_M).then_some((t_in, face))
}

fn hit_sphere(p: &Vector3<f64>, d: &Vector3<f64>, s: &ResolvedSphere) -> Option<f64> {
    let oc = p - Vector3::from(s.centre);
    let (a, b, c) = (
        d.dot(d),
        2.0 * d.dot(&oc),
        oc.dot(&oc) - s.radius_m * s.radius_m,
    );
    let disc = b * b - 4.0 * a * c;
    if disc <= 0.0 || c <= 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / (2.0 * a);
    (t > NEAR_M).then_some(t)
}

/// Render `scene` from `pose` with the target at `target` and the light `gain`;
/// `noise: None` gives the exact frame.
pub fn render(
    scene: &Scene,
    pose: &CameraPose,
    target: &Vector3<f64>,
    gain: f64,
    noise: Option<(&NaiveNoise, &mut ChaCha8Rng)>,
    out: &mut RgbdFrame,
) {
    let r = pose.attitude.to_rotation_matrix();
    let p = pose.position;
    let light = Vector3::from(scene.light_dir);
    let ball = ResolvedSphere {
        centre: (*target).into(),
        radius_m: scene.target_radius_m,
        rgb: scene.target_rgb,
    };
    let mut balls: Vec<&ResolvedSphere> = scene.spheres.iter().collect();
    balls.push(&ball);
    let mut noise = noise;
    for row in 0..FRAME_HEIGHT {
        for col in 0..FRAME_WIDTH {
            let body = Vector3::new(
                1.0,
                (col as f64 + 0.5 - CAMERA_CX) / hal::camera_fx(),
                (row as f64 + 0.5 - CAMERA_CY) / hal::camera_fy(),
            );
            let d = r * body;
            let (mut t, face) = hit_box_inside(&p, &d, &scene.room);
            let mut colour = scene.room.face_rgb[face].map(f64::from);
            for b in &scene.boxes {
                if let Some((tb, f)) = hit_box_outside(&p, &d, b) {
                    if tb < t {
                        t = tb;
                        colour = b.face_rgb[f].map(f64::from);
                    }
                }
            }
            for s in &balls {
                if let Some(ts) = hit_sphere(&p, &d, s) {
                    if ts < t {
                        t = ts;
                        let n = (p + d * ts - Vector3::from(s.centre)) / s.radius_m;
                        let shade = 0.6 + 0.4 * n.dot(&light).max(0.0);
                        colour = s.rgb.map(|c| f64::from(c) * shade);
                    }
                }
            }
            let i = row * FRAME_WIDTH + col;
            let mut depth = t * 1000.0;
            for (o, c) in out.rgb[i * 3..i * 3 + 3].iter_mut().zip(colour) {
                let mut v = c * gain;
                if let Some((n, rng)) = noise.as_mut() {
                    let z: f64 = StandardNormal.sample(*rng);
                    v += z * n.rgb_sigma_levels;
                }
                *o = v.clamp(0.0, 255.0) as u8;
            }
            if let Some((n, rng)) = noise.as_mut() {
                let z: f64 = StandardNormal.sample(*rng);
                depth *= 1.0 + z * n.depth_frac;
                if rng.random::<f64>() < n.hole_fraction {
                    depth = 0.0;
                }
            }
            let mm = depth as u16;
            out.depth_mm[i] = if (DEPTH_MIN_MM..=DEPTH_MAX_MM).contains(&mm) {
                mm
            } else {
                0
            };
        }
    }
}
