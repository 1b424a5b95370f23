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
/// z-buffer); and a row's worth of scratch for the objects.
pub struct Target<'a> {
    pub rgb: &'a mut [u8],
    pub z_mm: &'a mut [u16],
    pub row_z: &'a mut [u16],
    pub row_shade: &'a mut [u8],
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

/// Split the columns `c0..c1` into runs, each owned by the line that is largest there:
/// the upper envelope of affine functions is convex, so each line owns at most one run,
/// and the switches are where two lines cross. Returns the runs as (line, start, end),
/// at most one a line (a list, not a callback: the caller's loop over the runs is then
/// compiled with the caller's AVX2, which a closure's body would not be).
#[inline(always)]
fn upper_runs(lines: &[Line], c0: usize, c1: usize) -> Runs {
    let mut runs = Runs::default();
    let mut col = c0;
    while col < c1 {
        let u = col as f64 + 0.5;
        let mut best = 0;
        for f in 1..lines.len() {
            if at(lines[f], u) > at(lines[best], u) {
                best = f;
            }
        }
        let l = lines[best];
        let mut switch_u = f64::INFINITY;
        for (f, m) in lines.iter().enumerate() {
            if f != best && m.1 > l.1 {
                switch_u = switch_u.min((l.0 - m.0) / (m.1 - l.1));
            }
        }
        // Columns whose centre lies at or before the switch stay on this line.
        let end = if switch_u >= c1 as f64 {
            c1
        } else {
            ((switch_u - 0.5).floor() + 1.0).max(0.0) as usize
        }
        .clamp(col + 1, c1);
        // A line owns one run; should rounding ever split one, the last slot still
        // covers the rest of the row.
        let end = if runs.len + 1 == MAX_RUNS { c1 } else { end };
        runs.items[runs.len] = (best, col, end);
        runs.len += 1;
        col = end;
    }
    runs
}

/// Runs a row can hold: one a line, and the room has six faces; room to spare.
const MAX_RUNS: usize = 12;

/// Runs of [`upper_runs`]: (line, first column, end column).
#[derive(Debug, Default, Clone, Copy)]
struct Runs {
    items: [(usize, usize, usize); MAX_RUNS],
    len: usize,
}

impl Runs {
    fn iter(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        self.items[..self.len].iter().copied()
    }
}

/// The room from inside. Every pixel hits exactly one face: the one whose inverse
/// distance is largest, so each face owns one run of a row, filled flat.
#[inline(always)]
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
        for (f, s, e) in upper_runs(&lines, 0, w).iter() {
            fill_colour(&mut rgb_row[s * 3..e * 3], colours[f]);
            let l = lines[f];
            depth_run(&mut z_row[s..e], (at(l, s as f64 + 0.5), l.1));
        }
    }
}

/// One colour over a run: 32 pixels of it built once, then stored a block at a time
/// (vector stores, no call a block).
#[inline(always)]
fn fill_colour(rgb: &mut [u8], colour: [u8; 3]) {
    let block: [u8; 96] = std::array::from_fn(|i| colour[i % 3]);
    let mut blocks = rgb.chunks_exact_mut(96);
    for b in &mut blocks {
        b.copy_from_slice(&block);
    }
    let rest = blocks.into_remainder();
    rest.copy_from_slice(&block[..rest.len()]);
}

/// Depth over a run of a plane whose inverse distance is `a + b·i` (1/m) at its i-th
/// pixel: `1000 / (a + b·i)` mm.
#[inline(always)]
fn depth_run(z_mm: &mut [u16], inv_t: Line) {
    let (a, b) = ((inv_t.0 * 1e-3) as f32, (inv_t.1 * 1e-3) as f32);
    for (z, i) in z_mm.iter_mut().zip(0i32..) {
        *z = mm_rounded(1.0 / (a + b * i as f32));
    }
}

/// A flat run drawn over what is there where it is nearer: in one go when all of it is
/// (the usual case: the room behind it).
#[inline(always)]
fn merge_flat(rgb: &mut [u8], z_mm: &mut [u16], z_new: &[u16], colour: [u8; 3]) {
    let nearer = z_new.iter().zip(z_mm.iter()).filter(|(n, o)| n < o).count();
    if nearer == z_new.len() {
        z_mm.copy_from_slice(z_new);
        fill_colour(rgb, colour);
        return;
    }
    for ((px, old), &new) in rgb.chunks_exact_mut(3).zip(z_mm.iter_mut()).zip(z_new) {
        if new < *old {
            *old = new;
            px.copy_from_slice(&colour);
        }
    }
}

/// `x` rounded to a u16, saturating, by the float's own rounding: added to 2²³ its
/// mantissa holds the integer. An `as u16` cast does the same one lane at a time; this
/// vectorises (SSE2 has no float → u16 conversion).
#[inline(always)]
fn mm_rounded(x: f32) -> u16 {
    let x = x.clamp(0.0, 65535.0);
    ((x + 8_388_608.0).to_bits() & 0xFFFF) as u16
}

/// A box seen from outside, by the slab method on inverse distances: the ray is inside
/// the box between the last entry and the first exit, i.e. where the smallest entering
/// `1/t` exceeds every leaving one. Those are affine inequalities in the column, so the
/// box covers one run of a row; within it the entry face (the smallest entering `1/t`)
/// changes at most twice.
#[inline(always)]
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
        // Entering planes (with their face) and leaving planes as lines in u.
        let mut near = [((0.0, 0.0), 0usize); 3];
        let mut n_near = 0;
        let mut far = [(0.0, 0.0); 6];
        for k in 0..3 {
            let [lo, hi] = rel[k];
            let (l_lo, l_hi) = ((a[k] / lo, b[k] / lo), (a[k] / hi, b[k] / hi));
            if lo > 0.0 {
                near[n_near] = (l_lo, 2 * k);
                (far[2 * k], far[2 * k + 1]) = (l_hi, l_hi);
                n_near += 1;
            } else if hi < 0.0 {
                near[n_near] = (l_hi, 2 * k + 1);
                (far[2 * k], far[2 * k + 1]) = (l_lo, l_lo);
                n_near += 1;
            } else {
                (far[2 * k], far[2 * k + 1]) = (l_lo, l_hi);
            }
        }
        let near = &near[..n_near];
        let mut constraints = [(0.0, 0.0); 21];
        let mut n = 0;
        for (nl, _) in near {
            constraints[n] = *nl;
            n += 1;
            for fl in &far {
                constraints[n] = (nl.0 - fl.0, nl.1 - fl.1);
                n += 1;
            }
        }
        let Some((c0, c1)) = positive_run(&constraints[..n], rect.c0, rect.c1) else {
            continue;
        };
        let negated: [Line; 3] =
            std::array::from_fn(|j| near.get(j).map_or((0.0, 0.0), |(l, _)| (-l.0, -l.1)));
        let rgb_row = &mut out.rgb[row * w * 3..(row + 1) * w * 3];
        let z_row = &mut out.z_mm[row * w..(row + 1) * w];
        let scratch = &mut *out.row_z;
        for (j, s, e) in upper_runs(&negated[..n_near], c0, c1).iter() {
            let (l, face) = near[j];
            let z_new = &mut scratch[..e - s];
            depth_run(z_new, (at(l, s as f64 + 0.5), l.1));
            merge_flat(
                &mut rgb_row[s * 3..e * 3],
                &mut z_row[s..e],
                z_new,
                colours[face],
            );
        }
    }
}

/// The columns in `c0..c1` whose centres satisfy every `a + b·u > 0`, if any.
fn positive_run(lines: &[Line], c0: usize, c1: usize) -> Option<(usize, usize)> {
    let (mut lo, mut hi) = (c0 as f64 + 0.5, c1 as f64 - 0.5);
    for &(a, b) in lines {
        if b > 0.0 {
            lo = lo.max(-a / b);
        } else if b < 0.0 {
            hi = hi.min(-a / b);
        } else if a <= 0.0 {
            return None;
        }
    }
    column_run(lo, hi, c0, c1)
}

/// Columns whose centres lie in [lo, hi] (u coordinates), within `c0..c1`.
fn column_run(lo: f64, hi: f64, c0: usize, c1: usize) -> Option<(usize, usize)> {
    // NaN bounds (a degenerate ray) give no run.
    if lo.is_nan() || hi.is_nan() || lo > hi {
        return None;
    }
    let first = (lo - 0.5).ceil().max(c0 as f64);
    let last = ((hi - 0.5).floor() + 1.0).min(c1 as f64);
    (first < last).then_some((first as usize, last as usize))
}

/// Shading levels of a ball, from the ambient floor to fully lit.
const SHADE_LEVELS: usize = 64;

/// A ball, Lambert-shaded towards `light_cam` (camera frame). Returns the pixels it won.
/// Each row: the run where the ray meets it (a quadratic in the column), its depth and
/// shade over the run in one vectorised pass, then the z-test.
#[inline(always)]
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
    let lut: [[u8; 3]; SHADE_LEVELS] = std::array::from_fn(|i| {
        let shade = AMBIENT + DIFFUSE * i as f64 / (SHADE_LEVELS - 1) as f64;
        ball.rgb.map(|v| (f64::from(v * gain) * shade) as u8)
    });
    let l = light_cam;
    let cl = (c.dot(l) / r) as f32;
    let (ky, ly, k32) = (c.y as f32, (l.y / r) as f32, k as f32);
    let ddy = (1.0 / view.fx) as f32;
    let w = view.width;
    let mut won = 0;
    for row in rect.r0..rect.r1 {
        let dz = (row as f64 + 0.5 - view.cy) / view.fy;
        let (dc_row, dd_row) = (c.x + dz * c.z, 1.0 + dz * dz);
        // The discriminant is a quadratic in dy: where it is positive is one run.
        let (qa, qb, qc) = (
            c.y * c.y - k,
            2.0 * dc_row * c.y,
            dc_row * dc_row - dd_row * k,
        );
        let run = if qa < 0.0 {
            let disc = qb * qb - 4.0 * qa * qc;
            if disc <= 0.0 {
                continue;
            }
            let s = disc.sqrt();
            let (d0, d1) = ((-qb + s) / (2.0 * qa), (-qb - s) / (2.0 * qa));
            let u = |d: f64| view.cx + view.fx * d;
            column_run(u(d0.min(d1)), u(d0.max(d1)), rect.c0, rect.c1)
        } else {
            Some((rect.c0, rect.c1))
        };
        let Some((c0, c1)) = run else {
            continue;
        };
        let n = c1 - c0;
        let dy0 = ((c0 as f64 + 0.5 - view.cx) / view.fx) as f32;
        let (dc_row, dd_row) = (dc_row as f32, dd_row as f32);
        let dl_row = ((l.x + dz * l.z) / r) as f32;
        let top = (SHADE_LEVELS - 1) as f32;
        for ((z, shade), j) in out.row_z[..n]
            .iter_mut()
            .zip(out.row_shade[..n].iter_mut())
            .zip(0i32..)
        {
            let dy = dy0 + ddy * j as f32;
            let dc = dc_row + dy * ky;
            let dd = dd_row + dy * dy;
            let disc = (dc * dc - dd * k32).max(0.0);
            let t = (dc - disc.sqrt()) / dd;
            let outside = dc * dc - dd * k32 <= 0.0 || t <= NEAR_M as f32;
            *z = if outside {
                u16::MAX
            } else {
                mm_rounded(t * 1000.0)
            };
            // n·l = (t·d − c)·l / r, with d·l affine in dy.
            let lambert = (t * (dl_row + dy * ly) - cl).clamp(0.0, 1.0);
            *shade = mm_rounded(lambert * top) as u8;
        }
        let rgb_row = &mut out.rgb[row * w * 3..(row + 1) * w * 3];
        let z_row = &mut out.z_mm[row * w..(row + 1) * w];
        for ((px, old), (&new, &s)) in rgb_row[c0 * 3..c1 * 3]
            .chunks_exact_mut(3)
            .zip(z_row[c0..c1].iter_mut())
            .zip(out.row_z[..n].iter().zip(&out.row_shade[..n]))
        {
            if new < *old {
                *old = new;
                px.copy_from_slice(&lut[usize::from(s).min(SHADE_LEVELS - 1)]);
                won += 1;
            }
        }
    }
    won
}
