//! What the Kinect looks at: the room, the target, the clutter, the lights. The
//! parameters are what a test or the flight configures; [`Scene`] is the same world
//! resolved for one seed (tints jittered, shading folded into the colours).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// An axis-aligned box in the room (NED, m): furniture on the floor, or a poster (a box
/// a centimetre thick against a wall).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneBox {
    pub min: [f64; 3],
    pub max: [f64; 3],
    pub rgb: [u8; 3],
}

/// A ball in the room (NED centre, m).
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSphere {
    pub centre: [f64; 3],
    pub radius_m: f64,
    pub rgb: [u8; 3],
}

/// Everything the renderer draws and how noisy it is. `Default` is the flight scene.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraSceneParams {
    /// The room's inside corners, NED, m (floor at z = 0, the ceiling at `room_min[2]`).
    pub room_min: [f64; 3],
    pub room_max: [f64; 3],
    pub floor_rgb: [u8; 3],
    pub wall_rgb: [u8; 3],
    pub ceiling_rgb: [u8; 3],
    /// Each wall, the floor and the ceiling get their tint scaled by a seeded factor
    /// within ±this (fraction), so that two seeds are two rooms.
    pub tint_jitter: f64,
    /// The tracked red sphere (SPEC §8: 0.20 m across).
    pub target_radius_m: f64,
    pub target_rgb: [u8; 3],
    pub boxes: Vec<SceneBox>,
    pub spheres: Vec<SceneSphere>,
    /// A small red ball, drawn when `distractor_on` (or the `distractor` fault).
    pub distractor: SceneSphere,
    pub distractor_on: bool,
    /// Slow change of the room's light, fraction either way (0.4 = ±40 %).
    pub lighting_swing: f64,
    /// The swing is two sines with seeded phases and periods within this range, s.
    pub lighting_period_s: [f64; 2],
    /// RGB sensor noise, standard deviation as a fraction of full scale (the thesis
    /// adds 10 %, ch. 4.1.1).
    pub rgb_noise_sigma: f64,
    /// Depth noise, standard deviation as a fraction of the range (Kinect v1: ≈1.5 %).
    pub depth_noise_frac: f64,
    /// Share of pixels lost to random depth holes (small blobs, as the Kinect drops
    /// speckle it cannot match).
    pub random_hole_fraction: f64,
    /// No depth on either side of a depth step (the IR projector's shadow and the
    /// matcher's failure at edges; the baseline is horizontal, so only left/right).
    pub edge_holes: bool,
    /// RGB exposure for motion blur, s.
    pub exposure_s: f64,
    /// Below this smear length (px) no blur is drawn.
    pub blur_min_px: f64,
}

/// Orange at OpenCV hue ≈ 15 and magenta at ≈ 160: just outside red's band (≤ 10,
/// ≥ 170), so that noise pushes some of their pixels in and the pipeline must cope.
pub const ORANGE: [u8; 3] = [235, 125, 20];
pub const MAGENTA: [u8; 3] = [220, 30, 157];

impl Default for CameraSceneParams {
    fn default() -> CameraSceneParams {
        let poster = |y0: f64, y1: f64, z0: f64, z1: f64, rgb| SceneBox {
            min: [4.99, y0, z0],
            max: [5.0, y1, z1],
            rgb,
        };
        CameraSceneParams {
            // 8 m × 6 m × 3 m; take-off at the origin, 3 m from the south wall.
            room_min: [-3.0, -3.0, -3.0],
            room_max: [5.0, 3.0, 0.0],
            floor_rgb: [120, 110, 95],
            wall_rgb: [200, 200, 190],
            ceiling_rgb: [225, 225, 225],
            tint_jitter: 0.1,
            target_radius_m: 0.10,
            target_rgb: [230, 30, 25],
            boxes: vec![
                // Furniture, in view from the hold but clear of the target's walk.
                SceneBox {
                    min: [3.4, -2.2, -0.8],
                    max: [4.2, -1.5, 0.0],
                    rgb: ORANGE,
                },
                SceneBox {
                    min: [3.2, 1.2, -0.5],
                    max: [3.8, 1.9, 0.0],
                    rgb: [90, 90, 95],
                },
                SceneBox {
                    min: [1.5, 2.5, -1.8],
                    max: [2.1, 2.95, 0.0],
                    rgb: [140, 95, 60],
                },
                // Posters on the north wall (beyond the depth range: colour only).
                poster(-1.6, -0.6, -2.0, -1.2, MAGENTA),
                poster(0.4, 1.4, -2.2, -1.4, [40, 90, 200]),
                poster(1.8, 2.6, -1.6, -0.8, ORANGE),
            ],
            spheres: vec![
                SceneSphere {
                    centre: [2.8, -0.9, -0.2],
                    radius_m: 0.2,
                    rgb: ORANGE,
                },
                SceneSphere {
                    centre: [3.0, 0.9, -0.15],
                    radius_m: 0.15,
                    rgb: MAGENTA,
                },
                SceneSphere {
                    centre: [4.0, 0.3, -0.25],
                    radius_m: 0.25,
                    rgb: [60, 160, 70],
                },
                SceneSphere {
                    centre: [3.4, 1.75, -0.6],
                    radius_m: 0.1,
                    rgb: [235, 235, 230],
                },
            ],
            // On the grey box's top: at 3.5 m it is ≈6 px across, far below the
            // target's ≈3900 px blob at the 1.5 m hold.
            distractor: SceneSphere {
                centre: [3.5, 1.5, -0.54],
                radius_m: 0.04,
                rgb: [225, 25, 30],
            },
            distractor_on: false,
            lighting_swing: 0.4,
            lighting_period_s: [8.0, 25.0],
            rgb_noise_sigma: 0.10,
            depth_noise_frac: 0.015,
            random_hole_fraction: 0.005,
            edge_holes: true,
            exposure_s: 0.010,
            blur_min_px: 2.0,
        }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SceneParamError {
    #[error("camera scene: {0}")]
    Invalid(&'static str),
}

/// `lo < hi`, and neither is NaN.
fn ordered(lo: f64, hi: f64) -> bool {
    lo.partial_cmp(&hi) == Some(std::cmp::Ordering::Less)
}

impl CameraSceneParams {
    /// A scene without noise, holes, blur or light swing: for tests that measure
    /// geometry.
    pub fn clean() -> CameraSceneParams {
        CameraSceneParams {
            lighting_swing: 0.0,
            rgb_noise_sigma: 0.0,
            depth_noise_frac: 0.0,
            random_hole_fraction: 0.0,
            edge_holes: false,
            blur_min_px: f64::INFINITY,
            ..CameraSceneParams::default()
        }
    }

    /// The first problem, if any ([`CameraSceneParams::problems`] has them all).
    pub fn validate(&self) -> Result<(), SceneParamError> {
        match self.problems().first() {
            Some(m) => Err(SceneParamError::Invalid(m)),
            None => Ok(()),
        }
    }

    /// Every problem with the scene, in the order checked.
    pub fn problems(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        let mut bad = |m| out.push(m);
        if (0..3).any(|k| !ordered(self.room_min[k], self.room_max[k])) {
            bad("room_min must be below room_max on every axis");
        }
        let finite_pos = |v: f64| v.is_finite() && v >= 0.0;
        if !(self.target_radius_m.is_finite() && self.target_radius_m > 0.0) {
            bad("target_radius_m must be > 0");
        }
        let balls = self.spheres.iter().chain(std::iter::once(&self.distractor));
        if balls
            .into_iter()
            .any(|s| !(s.radius_m.is_finite() && s.radius_m > 0.0))
        {
            bad("sphere radii must be > 0");
        }
        if self
            .boxes
            .iter()
            .any(|b| (0..3).any(|k| !ordered(b.min[k], b.max[k])))
        {
            bad("box min must be below max on every axis");
        }
        let fractions = [
            self.tint_jitter,
            self.lighting_swing,
            self.rgb_noise_sigma,
            self.depth_noise_frac,
            self.random_hole_fraction,
            self.exposure_s,
        ];
        if !fractions.iter().all(|&v| finite_pos(v)) || self.tint_jitter >= 1.0 {
            bad("jitter, swing, noise, holes and exposure must be finite and ≥ 0");
        }
        if self.random_hole_fraction > 0.5 || self.lighting_swing >= 1.0 {
            bad("holes at most 0.5, light swing below 1");
        }
        let [p0, p1] = self.lighting_period_s;
        if !(p0.is_finite() && p1.is_finite() && p0 > 0.0 && p0 <= p1) {
            bad("lighting periods must be 0 < min ≤ max");
        }
        if self.blur_min_px.is_nan() || self.blur_min_px < 0.0 {
            bad("blur_min_px must be ≥ 0");
        }
        out
    }
}

/// Brightness of a surface by the way it faces (−z is up): top faces catch the ceiling
/// lights, side faces less, bottoms least. Index: 2·axis + (0 = the face at min,
/// 1 = at max) — a face at the min corner faces −axis.
pub const FACE_SHADE: [f32; 6] = [0.80, 0.75, 0.70, 0.85, 1.00, 0.50];
/// The room is seen from inside: its floor (z max) faces up, its ceiling down.
pub const ROOM_SHADE: [f32; 6] = [0.80, 0.75, 0.70, 0.85, 0.60, 0.95];

/// One coloured axis-aligned box, faces pre-shaded.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedBox {
    pub min: [f64; 3],
    pub max: [f64; 3],
    pub face_rgb: [[f32; 3]; 6],
}

#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedSphere {
    pub centre: [f64; 3],
    pub radius_m: f64,
    pub rgb: [f32; 3],
}

/// The scene for one seed.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// The room, faces in [`ROOM_SHADE`] order, pre-shaded and jittered.
    pub room: ResolvedBox,
    pub boxes: Vec<ResolvedBox>,
    pub spheres: Vec<ResolvedSphere>,
    pub distractor: ResolvedSphere,
    pub target_radius_m: f64,
    pub target_rgb: [f32; 3],
    /// Unit vector towards the lights, NED (overhead, a little south-west).
    pub light_dir: [f64; 3],
    lighting: Lighting,
}

/// The room light's slow swing: the mean of two seeded sines, within ±`swing`.
#[derive(Debug, Clone, PartialEq)]
struct Lighting {
    swing: f64,
    omega: [f64; 2],
    phase: [f64; 2],
}

fn rgb_f32(c: [u8; 3]) -> [f32; 3] {
    c.map(f32::from)
}

fn shaded(c: [f32; 3], shade: f32) -> [f32; 3] {
    c.map(|v| v * shade)
}

impl Scene {
    pub fn resolve(p: &CameraSceneParams, seed: u64) -> Scene {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x005C_E1E0_F00D);
        let mut jitter = |c: [u8; 3]| {
            let k = if p.tint_jitter > 0.0 {
                1.0 + rng.random_range(-p.tint_jitter..=p.tint_jitter)
            } else {
                1.0
            };
            rgb_f32(c).map(|v| v * k as f32)
        };
        let wall = |j: &mut dyn FnMut([u8; 3]) -> [f32; 3], face: usize, c: [u8; 3]| {
            shaded(j(c), ROOM_SHADE[face])
        };
        let room_faces = [
            wall(&mut jitter, 0, p.wall_rgb),
            wall(&mut jitter, 1, p.wall_rgb),
            wall(&mut jitter, 2, p.wall_rgb),
            wall(&mut jitter, 3, p.wall_rgb),
            wall(&mut jitter, 4, p.ceiling_rgb),
            wall(&mut jitter, 5, p.floor_rgb),
        ];
        let resolve_box = |b: &SceneBox| ResolvedBox {
            min: b.min,
            max: b.max,
            face_rgb: std::array::from_fn(|f| shaded(rgb_f32(b.rgb), FACE_SHADE[f])),
        };
        let resolve_ball = |s: &SceneSphere| ResolvedSphere {
            centre: s.centre,
            radius_m: s.radius_m,
            rgb: rgb_f32(s.rgb),
        };
        let [p0, p1] = p.lighting_period_s;
        let mut period = || rng.random_range(p0..=p1);
        let omega = [
            std::f64::consts::TAU / period(),
            std::f64::consts::TAU / period(),
        ];
        let phase = [
            rng.random_range(0.0..std::f64::consts::TAU),
            rng.random_range(0.0..std::f64::consts::TAU),
        ];
        let l = [-0.3, -0.2, -1.0f64];
        let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        Scene {
            room: ResolvedBox {
                min: p.room_min,
                max: p.room_max,
                face_rgb: room_faces,
            },
            boxes: p.boxes.iter().map(resolve_box).collect(),
            spheres: p.spheres.iter().map(resolve_ball).collect(),
            distractor: resolve_ball(&p.distractor),
            target_radius_m: p.target_radius_m,
            target_rgb: rgb_f32(p.target_rgb),
            light_dir: l.map(|v| v / n),
            lighting: Lighting {
                swing: p.lighting_swing,
                omega,
                phase,
            },
        }
    }

    /// The room light at `t_s`, as a gain on every colour (1 = nominal).
    pub fn lighting_gain(&self, t_s: f64) -> f64 {
        let l = &self.lighting;
        let s =
            ((l.omega[0] * t_s + l.phase[0]).sin() + (l.omega[1] * t_s + l.phase[1]).sin()) / 2.0;
        1.0 + l.swing * s
    }
}
