//! The Kinect as the plant sees it: a renderer that turns the room, the target and the
//! vehicle's pose into the registered RGB-D frame the onboard computer receives
//! ([`crate::hal::RgbdFrame`]), with the sensor's noise, holes and blur, and the truth
//! of what it drew. docs/VEHICLE.md, "Camera (plant)", describes the scene.
//!
//! Speed is part of the contract: a 640×480 frame in under a millisecond on the slowest
//! machine we measured (0.86 ms; `benches/camera.rs`, docs/PERFORMANCE.md), so that the
//! simulator can render at 30 fps and still run 20 times faster than real time.

mod blur;
mod noise;
mod render;
pub mod scene;

use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::hal::{self, CAMERA_CX, CAMERA_CY, FRAME_HEIGHT, FRAME_WIDTH, RgbdFrame};
use crate::rigid_body::RigidBody;
use blur::BlurScratch;
use noise::NoiseTables;
pub use render::NEAR_M;
use render::{Target, View};
pub use scene::{
    CameraSceneParams, ResolvedBox, ResolvedSphere, Scene, SceneBox, SceneParamError, SceneSphere,
};

/// Where the camera is and how fast it turns. The camera sits at the body's origin
/// with its axes on the body's (SPEC §8).
#[derive(Debug, Clone, PartialEq)]
pub struct CameraPose {
    /// NED, m.
    pub position: Vector3<f64>,
    /// Body → NED.
    pub attitude: UnitQuaternion<f64>,
    /// Body rate, rad/s (motion blur).
    pub body_rate: Vector3<f64>,
}

impl CameraPose {
    /// The true pose of the vehicle's body.
    pub fn of_body(body: &RigidBody) -> CameraPose {
        CameraPose {
            position: body.position,
            attitude: body.attitude,
            body_rate: body.omega,
        }
    }
}

/// One change to the scene the camera sees. The simulator's faults (`--fault`, a
/// script's `fault`) name them; the plant knows only what each does to the room.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SceneFault {
    /// Gain on the room light (1 = nominal, 0.5 = half as bright).
    Lighting(f64),
    /// The small red distractor ball is there or not.
    Distractor(bool),
    /// Factor on the camera's RGB noise.
    CameraNoise(f64),
    /// The target is hidden behind an object for this many seconds.
    TargetOccluded(f64),
}

/// The scene faults in force: what the renderer reads each frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneFaults {
    /// Gain on the room light (1 = nominal), on top of its slow swing.
    pub lighting_gain: f64,
    /// Draw the small red distractor ball.
    pub distractor: bool,
    /// Factor on the RGB noise (1 = nominal).
    pub rgb_noise_scale: f64,
    /// Until this time (s) a grey ball stands between the camera and the target.
    pub target_hidden_until_s: f64,
}

impl Default for SceneFaults {
    fn default() -> SceneFaults {
        SceneFaults {
            lighting_gain: 1.0,
            distractor: false,
            rgb_noise_scale: 1.0,
            target_hidden_until_s: f64::NEG_INFINITY,
        }
    }
}

impl SceneFaults {
    /// Take up `fault` at `now_s`.
    pub fn apply(&mut self, fault: SceneFault, now_s: f64) {
        match fault {
            SceneFault::Lighting(g) => self.lighting_gain = g,
            SceneFault::Distractor(on) => self.distractor = on,
            SceneFault::CameraNoise(k) => self.rgb_noise_scale = k,
            SceneFault::TargetOccluded(s) => self.target_hidden_until_s = now_s + s,
        }
    }
}

/// What the renderer drew, for tests and the truth file (never for the firmware).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderTruth {
    /// Some pixel of the target is visible.
    pub in_view: bool,
    /// Where the target's centre projects (u, v, px), if it is in front of the lens
    /// (may be outside the frame).
    pub centre_px: Option<(f64, f64)>,
    /// Pixels the target won (before blur).
    pub visible_area_px: u32,
    /// Lens to the target's centre, m.
    pub distance_m: f64,
    /// The target's centre in the body (= camera) frame, m.
    pub target_body_m: [f64; 3],
    /// The light gain of this frame (swing × fault).
    pub lighting_gain: f64,
    /// Blur radius drawn, px, [horizontal, vertical].
    pub blur_radius_px: [usize; 2],
}

/// The occluding ball of the `target-occluded` fault: radius, m, and how far in front
/// of the target it stands (it covers the target from any distance beyond ≈0.7 m).
const OCCLUDER_RADIUS_M: f64 = 0.3;
const OCCLUDER_AHEAD_M: f64 = 0.35;
const OCCLUDER_RGB: [f32; 3] = [128.0, 128.0, 124.0];

/// Roll smears the image round its centre: taken as sideways and vertical smear at this
/// typical radius, px.
const ROLL_BLUR_RADIUS_PX: f64 = 200.0;

#[derive(Debug, Clone)]
pub struct CameraRenderer {
    params: CameraSceneParams,
    scene: Scene,
    noise: NoiseTables,
    /// Two draws a frame: the offsets into the noise tables.
    rng: ChaCha8Rng,
    z_mm: Vec<u16>,
    /// A row of depth and shade for the objects, and the blur's buffers.
    row_z: Vec<u16>,
    row_shade: Vec<u8>,
    blur: BlurScratch,
    pub faults: SceneFaults,
}

impl CameraRenderer {
    pub fn new(params: &CameraSceneParams, seed: u64) -> Result<CameraRenderer, SceneParamError> {
        params.validate()?;
        let (w, h) = (FRAME_WIDTH, FRAME_HEIGHT);
        Ok(CameraRenderer {
            params: params.clone(),
            scene: Scene::resolve(params, seed),
            noise: NoiseTables::new(
                seed,
                w,
                h,
                params.rgb_noise_sigma * 255.0,
                params.depth_noise_frac,
                params.random_hole_fraction,
            ),
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0xCA3E_AA00),
            z_mm: vec![u16::MAX; w * h],
            row_z: vec![0; w],
            row_shade: vec![0; w],
            blur: BlurScratch::default(),
            faults: SceneFaults::default(),
        })
    }

    pub fn params(&self) -> &CameraSceneParams {
        &self.params
    }

    /// The scene as resolved for this seed.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Render the frame exposed at `t_s` from `pose` with the target's centre at
    /// `target_ned` into `out` (made 640×480 if it is not).
    ///
    /// The per-pixel loops are compiled twice, for the x86-64 baseline and for AVX2
    /// (twice the lanes), and the CPU picks at run time. Both do the same IEEE
    /// operations in the same order (no fused multiply-adds), so a seeded frame is the
    /// same bytes on either.
    pub fn render(
        &mut self,
        pose: &CameraPose,
        target_ned: Vector3<f64>,
        t_s: f64,
        out: &mut RgbdFrame,
    ) -> RenderTruth {
        render_multiversioned(self, pose, target_ned, t_s, out)
    }

    /// The frame; inlined into both versions of [`Self::render`], as are the loops it
    /// calls.
    #[inline(always)]
    fn render_frame(
        &mut self,
        pose: &CameraPose,
        target_ned: Vector3<f64>,
        t_s: f64,
        out: &mut RgbdFrame,
    ) -> RenderTruth {
        let (w, h) = (FRAME_WIDTH, FRAME_HEIGHT);
        if out.width != w || out.height != h || out.rgb.len() != w * h * 3 {
            *out = RgbdFrame::kinect();
        }
        // The frame's draws come first, so the sequence does not depend on the scene.
        let rgb_offset = self.rng.random_range(0..noise::SLACK_PX);
        let depth_offset = self.rng.random_range(0..noise::SLACK_PX);
        let sigma = self.params.rgb_noise_sigma * 255.0 * self.faults.rgb_noise_scale.max(0.0);
        self.noise.set_rgb_sigma(sigma);

        let light_gain = self.scene.lighting_gain(t_s) * self.faults.lighting_gain.max(0.0);
        let gain = light_gain as f32;
        let view = View {
            width: w,
            height: h,
            fx: hal::camera_fx(),
            fy: hal::camera_fy(),
            cx: CAMERA_CX,
            cy: CAMERA_CY,
            r: *pose.attitude.to_rotation_matrix().matrix(),
            p: pose.position,
        };
        let light_cam = view.r.transpose() * Vector3::from(self.scene.light_dir);
        let scene = &self.scene;
        let mut target = Target {
            rgb: &mut out.rgb,
            z_mm: &mut self.z_mm,
            row_z: &mut self.row_z,
            row_shade: &mut self.row_shade,
        };
        render::draw_room(&view, &scene.room, gain, &mut target);
        for b in &scene.boxes {
            render::draw_box(&view, b, gain, &mut target);
        }
        for s in &scene.spheres {
            render::draw_sphere(&view, s, gain, &light_cam, &mut target);
        }
        if self.params.distractor_on || self.faults.distractor {
            render::draw_sphere(&view, &scene.distractor, gain, &light_cam, &mut target);
        }
        if t_s < self.faults.target_hidden_until_s {
            let towards_camera = (pose.position - target_ned)
                .try_normalize(1e-9)
                .unwrap_or_else(Vector3::zeros);
            let occluder = ResolvedSphere {
                centre: (target_ned + towards_camera * OCCLUDER_AHEAD_M).into(),
                radius_m: OCCLUDER_RADIUS_M,
                rgb: OCCLUDER_RGB,
            };
            render::draw_sphere(&view, &occluder, gain, &light_cam, &mut target);
        }
        // The target last: the pixels it wins are the pixels that show it.
        let ball = ResolvedSphere {
            centre: target_ned.into(),
            radius_m: scene.target_radius_m,
            rgb: scene.target_rgb,
        };
        let area = render::draw_sphere(&view, &ball, gain, &light_cam, &mut target);

        let blur = self.blur_radius(&view, &pose.body_rate);
        if blur != [0, 0] {
            blur::motion_blur(&mut out.rgb, &mut self.blur, w, h, blur);
        }
        self.noise.apply_rgb(&mut out.rgb, rgb_offset);
        self.noise.apply_depth(
            &self.z_mm,
            w,
            depth_offset,
            self.params.edge_holes,
            &mut out.depth_mm,
        );

        let body = view.to_camera(&target_ned);
        RenderTruth {
            in_view: area > 0,
            centre_px: view.project(&body),
            visible_area_px: area,
            distance_m: body.norm(),
            target_body_m: body.into(),
            lighting_gain: light_gain,
            blur_radius_px: blur,
        }
    }

    /// Smear over the exposure, px, as box radii; none below `blur_min_px`.
    fn blur_radius(&self, view: &View, rate: &Vector3<f64>) -> [usize; 2] {
        let e = self.params.exposure_s;
        let roll = ROLL_BLUR_RADIUS_PX * rate.x.abs();
        let smear = [
            e * (view.fx * rate.z.abs() + roll),
            e * (view.fy * rate.y.abs() + roll),
        ];
        smear.map(|s| {
            if s.is_finite() && s >= self.params.blur_min_px {
                (s / 2.0).round().max(1.0) as usize
            } else {
                0
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 build of the frame and the baseline build give the same bytes (the
    /// seeded simulator must not depend on the CPU it runs on), blurred or not.
    #[test]
    fn both_builds_draw_the_same_bytes() {
        let mut fast = CameraRenderer::new(&CameraSceneParams::default(), 7).expect("valid");
        let mut base = fast.clone();
        fast.faults.distractor = true;
        base.faults.distractor = true;
        let target = Vector3::new(1.5, 0.2, -1.1);
        for (k, yaw_rate) in [0.0, 2.5, -1.0].into_iter().enumerate() {
            let pose = CameraPose {
                position: Vector3::new(0.0, 0.1, -1.0),
                attitude: UnitQuaternion::from_euler_angles(0.03, -0.05, 0.1 * k as f64),
                body_rate: Vector3::new(0.4, 1.5, yaw_rate),
            };
            let (mut a, mut b) = (RgbdFrame::kinect(), RgbdFrame::kinect());
            let t = 0.5 + k as f64 / 30.0;
            let ta = fast.render(&pose, target, t, &mut a);
            let tb = base.render_frame(&pose, target, t, &mut b);
            assert_eq!(ta, tb);
            assert!(ta.in_view && ta.blur_radius_px != [0, 0] || k == 0);
            assert!(a.rgb == b.rgb && a.depth_mm == b.depth_mm, "frame {k}");
        }
    }
}

/// [`CameraRenderer::render`] compiled for the x86-64 baseline and for AVX2, the CPU's pick at
/// run time (`multiversion` detects it once). A free function: the crate cannot clone
/// methods.
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn render_multiversioned(
    camera: &mut CameraRenderer,
    pose: &CameraPose,
    target_ned: Vector3<f64>,
    t_s: f64,
    out: &mut RgbdFrame,
) -> RenderTruth {
    camera.render_frame(pose, target_ned, t_s, out)
}
