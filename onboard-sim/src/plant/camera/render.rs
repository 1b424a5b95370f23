//! The rasteriser. Every ray is written `D(u) = A + u·B` along a row (world frame,
//! scaled so its body-x component is 1): the distance `t` to a plane along it is then
//! the planar depth, and `1/t` is affine in `u`. The room, the boxes and the posters are
//! all axis-aligned, so every surface is drawn from affine functions of the column and
//! one division per pixel, for the depth; nothing is drawn outside its screen box.

use nalgebra::{Matrix3, Vector3};

use super::scene::{ResolvedBox, ResolvedSphere};

/// Nearest distance drawn, m (in front of the lens).
pub const NEAR_M: f64 = 0.05;

/// Spheres: how much light a face turned away from the lamps still gets (the room's
/// walls bounce plenty), and how much more the lit side gets.
const AMBIENT: f64 = 0.6;
const DIFFUSE: f64 = 0.4;

/// The camera for one frame: intrinsics and the pose, body → NED.
#[derive(Debug, Clone)]
pub struct View {
    pub width: usize,
    pub height: usize,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    /// Body → NED.
    pub r: Matrix3<f64>,
    /// Camera position, NED.
    pub p: Vector3<f64>,
}

/// Columns `c0..c1`, rows `r0..r1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rect {
    pub c0: usize,
    pub c1: usize,
    pub r0: usize,
    pub r1: usize,
}

/// The frame's two buffers while drawing: RGB and the true planar depth (mm, the
/// z-buffer).
pub struct Target<'a> {
    pub rgb: &'a mut [u8],
    pub z_mm: &'a mut [u16],
}

impl View {
    /// The row's ray `A + u·B` in NED (u = column coordinate, pixel centres at +0.5).
    pub fn row_ray(&self, row: usize) -> (Vector3<f64>, Vector3<f64>) {
        let down = (row as f64 + 0.5 - self.cy) / self.fy;
        let (c0, c1, c2) = (self.r.column(0), self.r.column(1), self.r.column(2));
        let b = c1 / self.fx;
        let a = c0 + c2 * down - c1 * (self.cx / self.fx);
        (a, b)
    }

    /// A NED point in the camera (= body) frame.
    pub fn to_camera(&self, ned: &Vector3<f64>) -> Vector3<f64> {
        self.r.transpose() * (ned - self.p)
    }

    /// The pixel a camera-frame point lands on (SPEC §8), if it is in front.
    pub fn project(&self, c: &Vector3<f64>) -> Option<(f64, f64)> {
        (c.x > NEAR_M).then(|| (self.cx + self.fx * c.y / c.x, self.cy + self.fy * c.z / c.x))
    }

    fn full(&self) -> Rect {
        Rect {
            c0: 0,
            c1: self.width,
            r0: 0,
            r1: self.height,
        }
    }

    /// The pixels that can show something inside the hull of these camera-frame
    /// points: `None` if all are behind the lens, the whole frame if some are.
    pub fn bounds(&self, points: impl IntoIterator<Item = Vector3<f64>>) -> Option<Rect> {
        let (mut front, mut behind) = (false, false);
        let (mut u0, mut u1, mut v0, mut v1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for c in points {
            match self.project(&c) {
                Some((u, v)) => {
                    front = true;
                    (u0, u1, v0, v1) = (u0.min(u), u1.max(u), v0.min(v), v1.max(v));
                }
                None => behind = true,
            }
        }
        if !front {
            return None;
        }
        if behind {
            return Some(self.full());
        }
        let clamp = |x: f64, n: usize| x.clamp(0.0, n as f64) as usize;
        let r = Rect {
            c0: clamp(u0.floor(), self.width),
            c1: clamp(u1.ceil(), self.width),
            r0: clamp(v0.floor(), self.height),
            r1: clamp(v1.ceil(), self.height),
        };
        (r.c0 < r.c1 && r.r0 < r.r1).then_some(r)
    }
}

fn lit(c: [f32; 3], gain: f32) -> [u8; 3] {
    // `as u8` saturates: bright light clips as a sensor does.
    c.map(|v| (v * gain) as u8)
}

/// An affine function of the column coordinate, `a + b·u`.
type Line = (f64, f64);

fn at(l: Line, u: f64) -> f64 {
    l.0 + l.1 * u
}

/// The room from inside. Every pixel hits exactly one face: the one whose inverse
/// distance is largest. The upper envelope of six affine functions is convex, so each
/// face owns one run of a row: the runs are found analytically and filled flat.
pub fn draw_room(view: &View, room: &ResolvedBox, gain: f32, out: &mut Target<'_>) {
    // A camera outside the room (or on a wall) is kept 1 cm inside it.
    let p: [f64; 3] =
        std::array::from_fn(|k| view.p[k].clamp(room.min[k] + 0.01, room.max[k] - 0.01));
    let colours = room.face_rgb.map(|c| lit(c, gain));
    let w = view.width;
    for row in 0..view.height {
        let (a, b) = view.row_ray(row);
        let lines: [Line; 6] = std::array::from_fn(|f| {
            let k = f / 2;
            let d = if f % 2 == 0 { room.min[k] } else { room.max[k] } - p[k];
            (a[k] / d, b[k] / d)
        });
        let rgb_row = &mut out.rgb[row * w * 3..(row + 1) * w * 3];
        let z_row = &mut out.z_mm[row * w..(row + 1) * w];
        let mut col = 0;
        while col < w {
            let u = col as f64 + 0.5;
            let mut face = 0;
            for f in 1..6 {
                if at(lines[f], u) > at(lines[face], u) {
                    face = f;
                }
            }
            let l = lines[face];
            let mut switch_u = f64::INFINITY;
            for (f, m) in lines.iter().enumerate() {
                if f != face && m.1 > l.1 {
                    switch_u = switch_u.min((l.0 - m.0) / (m.1 - l.1));
                }
            }
            // Columns whose centre lies at or before the switch stay on this face.
            let end = if switch_u >= w as f64 {
                w
            } else {
                ((switch_u - 0.5).floor() + 1.0).max(0.0) as usize
            }
            .clamp(col + 1, w);
            fill_run(
                &mut rgb_row[col * 3..end * 3],
                &mut z_row[col..end],
                (at(l, u), l.1),
                colours[face],
            );
            col = end;
        }
    }
}

/// A flat run: one colour, depth `1000 / (a + b·i)` mm at the i-th pixel.
fn fill_run(rgb: &mut [u8], z_mm: &mut [u16], inv_t: Line, colour: [u8; 3]) {
    for px in rgb.chunks_exact_mut(3) {
        px.copy_from_slice(&colour);
    }
    let (a, b) = ((inv_t.0 * 1e-3) as f32, (inv_t.1 * 1e-3) as f32);
    for (z, i) in z_mm.iter_mut().zip(0i32..) {
        *z = (1.0 / (a + b * i as f32)) as u16;
    }
}

/// A box seen from outside, by the slab method on inverse distances: the ray is inside
/// the box between the last entry and the first exit, i.e. where the smallest
/// entering `1/t` exceeds the largest leaving `1/t`. The entry face gives the colour.
pub fn draw_box(view: &View, bx: &ResolvedBox, gain: f32, out: &mut Target<'_>) {
    let rel: [[f64; 2]; 3] = std::array::from_fn(|k| {
        // A camera exactly on a face plane would divide by zero: nudge it outwards.
        let nudge = |d: f64| if d.abs() < 1e-6 { -1e-6 } else { d };
        [nudge(bx.min[k] - view.p[k]), nudge(bx.max[k] - view.p[k])]
    });
    if rel.iter().all(|[lo, hi]| *lo < 0.0 && *hi > 0.0) {
        return; // the camera is inside it
    }
    let corners = (0..8).map(|i| {
        let pick = |k: usize| {
            if i >> k & 1 == 0 {
                bx.min[k]
            } else {
                bx.max[k]
            }
        };
        view.to_camera(&Vector3::new(pick(0), pick(1), pick(2)))
    });
    let Some(rect) = view.bounds(corners) else {
        return;
    };
    let colours = bx.face_rgb.map(|c| lit(c, gain));
    let w = view.width;
    for row in rect.r0..rect.r1 {
        let (a, b) = view.row_ray(row);
        let mut near = [(f64::INFINITY, 0.0); 3];
        let mut near_face = [0usize; 3];
        let mut far = [(0.0, 0.0); 6];
        for k in 0..3 {
            let [lo, hi] = rel[k];
            let (l_lo, l_hi) = ((a[k] / lo, b[k] / lo), (a[k] / hi, b[k] / hi));
            if lo > 0.0 {
                (near[k], near_face[k], far[2 * k], far[2 * k + 1]) = (l_lo, 2 * k, l_hi, l_hi);
            } else if hi < 0.0 {
                (near[k], near_face[k], far[2 * k], far[2 * k + 1]) = (l_hi, 2 * k + 1, l_lo, l_lo);
            } else {
                (far[2 * k], far[2 * k + 1]) = (l_lo, l_hi);
            }
        }
        for col in rect.c0..rect.c1 {
            let u = col as f64 + 0.5;
            let (mut w_in, mut face) = (f64::INFINITY, 0);
            for k in 0..3 {
                let v = at(near[k], u);
                if v < w_in {
                    (w_in, face) = (v, near_face[k]);
                }
            }
            let w_out = far.iter().fold(0.0f64, |m, &l| m.max(at(l, u)));
            if !(w_in > w_out && w_in > 0.0 && w_in < 1.0 / NEAR_M) {
                continue;
            }
            let z = (1000.0 / w_in) as u16;
            let i = row * w + col;
            if z < out.z_mm[i] {
                out.z_mm[i] = z;
                out.rgb[i * 3..i * 3 + 3].copy_from_slice(&colours[face]);
            }
        }
    }
}

/// A ball, Lambert-shaded towards `light_cam` (camera frame). Returns the pixels it won.
pub fn draw_sphere(
    view: &View,
    ball: &ResolvedSphere,
    gain: f32,
    light_cam: &Vector3<f64>,
    out: &mut Target<'_>,
) -> u32 {
    let c = view.to_camera(&Vector3::from(ball.centre));
    let r = ball.radius_m;
    let k = c.norm_squared() - r * r;
    if k <= 0.0 {
        return 0; // the camera is inside it
    }
    let corners = (0..8).map(|i| {
        let s = |bit: usize| if i >> bit & 1 == 0 { -r } else { r };
        c + Vector3::new(s(0), s(1), s(2))
    });
    let Some(rect) = view.bounds(corners) else {
        return 0;
    };
    let w = view.width;
    let base = ball.rgb.map(|v| f64::from(v * gain));
    let mut won = 0;
    for row in rect.r0..rect.r1 {
        let dz = (row as f64 + 0.5 - view.cy) / view.fy;
        let (dc_row, dd_row) = (c.x + dz * c.z, 1.0 + dz * dz);
        for col in rect.c0..rect.c1 {
            let dy = (col as f64 + 0.5 - view.cx) / view.fx;
            let dc = dc_row + dy * c.y;
            let dd = dd_row + dy * dy;
            let disc = dc * dc - dd * k;
            if disc <= 0.0 {
                continue;
            }
            let t = (dc - disc.sqrt()) / dd;
            if t <= NEAR_M {
                continue;
            }
            let z = (t * 1000.0) as u16;
            let i = row * w + col;
            if z >= out.z_mm[i] {
                continue;
            }
            out.z_mm[i] = z;
            let n = (Vector3::new(t, t * dy, t * dz) - c) / r;
            let shade = AMBIENT + DIFFUSE * n.dot(light_cam).max(0.0);
            for (o, b) in out.rgb[i * 3..i * 3 + 3].iter_mut().zip(base) {
                *o = (b * shade) as u8;
            }
            won += 1;
        }
    }
    won
}
