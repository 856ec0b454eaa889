//! Closing the hand, after the search, as a person would (in the manner of GraspIt!'s
//! autoGrasp): first nothing may be inside the object, then each digit flexes until
//! it touches.
//!
//! 1. **Clear.** A digit whose capsules reach into the object extends, a few degrees
//!    at a time, at most to straight (zero flexion); if the palm, or a digit that is
//!    straight, still reaches in, the wrist backs away along the back of the hand.
//! 2. **Close.** Each digit flexes, its joints at fixed relative speeds (finger MCP,
//!    PIP 1, DIP 2/3; thumb CMC 1/2, MCP and IP 1) within their ranges of motion, by
//!    *conservative advancement*: every step is as long as the digit's gap to the
//!    object over a bound on how fast any of its points moves, so no step passes
//!    through the object. When a segment touches (gap within [`TOUCH_M`]) its joint
//!    stops and the joints beyond it go on, until the tip's segment touches, every
//!    joint reaches its limit, or the steps run out.
//!
//! Self-collision (a finger against another, or against the palm) is not modelled.

use glam::{Affine3A, Vec3};

use crate::hand::collision::{Core, segment_of};
use crate::hand::posture::joint as joint_rotation;
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::Surface;
use crate::metric::MetricConfig;

/// A part touches when its surface's gap to the object is at most this (metres).
pub const TOUCH_M: f32 = 0.0005;
/// How far a closing segment presses into the object, as a share of the penetration
/// allowance: the pad compressing, within what the metric allows.
pub const PRESS_SHARE: f32 = 0.6;
/// How far (metres) a closing step looks for the object: a digit farther away
/// advances as if it were this far.
pub const LOOK_AHEAD_M: f32 = 0.01;
/// Steps a digit may take closing.
pub const MAX_STEPS: usize = 60;
/// Flexion given up per step when a digit extends to clear the object (radians).
pub const OPEN_STEP_RAD: f32 = 0.05;
/// Steps a segment may take rolling onto its pad, each this much flexion of the joint
/// before it, and the pad gap that is enough.
pub const SETTLE_STEPS: usize = 12;
pub const SETTLE_STEP_RAD: f32 = 0.04;
pub const SETTLE_PAD_GAP_M: f32 = 0.0012;
/// Wrist retreats at most.
pub const MAX_RETREATS: usize = 12;
/// How far the hand may approach the object along the palm's normal (metres).
pub const MAX_APPROACH_M: f32 = 0.05;

/// Relative flexion speeds of a digit's three joints (fingers: MCP, PIP, DIP; thumb:
/// CMC, MCP, IP).
fn speeds(digit: usize) -> [f32; 3] {
    if digit == 4 {
        [0.5, 1.0, 1.0]
    } else {
        [1.0, 1.0, 2.0 / 3.0]
    }
}

/// What closing did.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Closing {
    /// How far the wrist backed away (metres).
    pub retreat_m: f32,
    /// How far the hand then approached along the palm's normal (metres).
    pub approach_m: f32,
    /// Digits that extended to clear the object.
    pub opened: u32,
    /// Digits whose tip segment, or a segment before it, touches.
    pub touching: u32,
    /// The sum over joints of how far flexion moved (radians).
    pub flexion_change_rad: f32,
    /// Where the fingers started from.
    pub start: Start,
}

struct Closer<'a> {
    surface: &'a Surface,
    hand: &'a Hand,
    /// How far a segment presses in (metres).
    press: f32,
}

impl Closer<'_> {
    /// Each segment's core of digit `d` in the object frame.
    fn cores(&self, posture: &Posture, m: &Affine3A, d: usize) -> [[Vec3; 2]; 3] {
        let pose = self.hand.forward(posture);
        std::array::from_fn(|k| segment_of(&pose, 3 * d + k).map(|p| m.transform_point3(p)))
    }

    /// The gap of a segment's surface to the object, looking `reach` beyond it; an
    /// overlap is negative. Only for segments known to be outside.
    fn gap(&self, core: [Vec3; 2], radius: f32, reach: f32) -> f32 {
        match self.surface.proximity(Core::Segment(core), radius + reach) {
            Some(p) => p.distance - radius,
            None => reach,
        }
    }

    /// How deep a segment reaches into the object (0 when clear), signed properly: a
    /// core inside is deep.
    fn depth(&self, core: [Vec3; 2], radius: f32) -> f32 {
        let mid = 0.5 * (core[0] + core[1]);
        let sd = self.surface.signed_distance(mid).distance;
        if sd < 0.0 {
            return radius - sd;
        }
        match self.surface.proximity(Core::Segment(core), radius) {
            Some(p) if p.distance == 0.0 || self.surface.is_inside_near(p.on_core, p.triangle) => radius + p.distance,
            Some(p) => radius - p.distance,
            None => 0.0,
        }
    }

    fn digit_depth(&self, posture: &Posture, m: &Affine3A, d: usize) -> f32 {
        let cores = self.cores(posture, m, d);
        (0..3)
            .map(|k| self.depth(cores[k], self.hand.collision.capsules[3 * d + k].radius))
            .fold(0.0, f32::max)
    }

    /// The smallest gap of any part of the hand (every segment and the palm), looking
    /// `reach` beyond it. Only for a hand known to be outside.
    fn hand_gap(&self, posture: &Posture, m: &Affine3A, reach: f32) -> f32 {
        let pose = self.hand.forward(posture);
        let c = &self.hand.collision;
        let mut gap = match self.surface.proximity(
            Core::Quad(c.palm.corners.map(|p| m.transform_point3(p))),
            c.palm.radius + reach,
        ) {
            Some(p) => p.distance - c.palm.radius,
            None => reach,
        };
        for cap in &c.capsules {
            let core = segment_of(&pose, cap.joint).map(|p| m.transform_point3(p));
            gap = gap.min(self.gap(core, cap.radius, reach));
        }
        gap
    }

    /// Moves the hand along the palm's normal towards the object until a part of it
    /// touches, by conservative advancement (a translation moves every point by its
    /// length); the distance moved, or `None` when nothing is touched within
    /// [`MAX_APPROACH_M`] (the hand then stays).
    fn approach(&self, posture: &Posture, wrist: &mut WristPose) -> Option<f32> {
        let m = wrist.matrix();
        let dir = m.transform_vector3(Vec3::NEG_Z).normalize_or_zero();
        let mut w = *wrist;
        let mut moved = 0.0;
        for _ in 0..MAX_STEPS {
            let gap = self.hand_gap(posture, &w.matrix(), LOOK_AHEAD_M);
            if gap <= TOUCH_M {
                *wrist = w;
                return Some(moved);
            }
            let step = (gap - 0.5 * TOUCH_M).min(MAX_APPROACH_M - moved);
            if step <= 0.0 {
                break;
            }
            w.translation += dir * step;
            moved += step;
        }
        None
    }

    fn palm_depth(&self, m: &Affine3A) -> f32 {
        let palm = &self.hand.collision.palm;
        let quad = palm.corners.map(|c| m.transform_point3(c));
        let anchor = m.transform_point3(self.hand.sensors[palm.anchor].rest);
        let sd = self.surface.signed_distance(anchor).distance;
        if sd < 0.0 {
            return palm.radius - sd;
        }
        match self.surface.proximity(Core::Quad(quad), palm.radius) {
            Some(p) if p.distance == 0.0 || self.surface.is_inside_near(p.on_core, p.triangle) => {
                palm.radius + p.distance
            }
            Some(p) => palm.radius - p.distance,
            None => 0.0,
        }
    }

    /// Extends digit `d` until it is clear or straight; whether it is clear.
    fn open(&self, posture: &mut Posture, m: &Affine3A, d: usize) -> bool {
        let v = speeds(d);
        for _ in 0..64 {
            if self.digit_depth(posture, m, d) <= 0.0 {
                return true;
            }
            let mut moved = false;
            for k in 0..3 {
                let (c, _, _) = self.hand.flexion(posture, 3 * d + k);
                let step = (v[k] * OPEN_STEP_RAD).min(c.max(0.0));
                if step > 0.0 {
                    self.hand.flex(posture, 3 * d + k, -step);
                    moved = true;
                }
            }
            if !moved {
                return false;
            }
        }
        self.digit_depth(posture, m, d) <= 0.0
    }

    /// Closes digit `d` by conservative advancement; whether it touches. A digit that
    /// touches nothing goes back to where it started.
    fn close(&self, posture: &mut Posture, m: &Affine3A, d: usize) -> bool {
        let start = *posture;
        let touched = self.close_digit(posture, m, d);
        if !touched {
            posture[9 * d..9 * d + 9].copy_from_slice(&start[9 * d..9 * d + 9]);
        } else {
            for k in [2, 1] {
                self.settle(posture, m, d, k);
            }
        }
        touched
    }

    /// How far segment `k` of digit `d` presses in (its core's overlap with the
    /// object, metres; 0 when clear), for a segment known to be outside.
    fn press_depth(&self, posture: &Posture, m: &Affine3A, d: usize, k: usize) -> f32 {
        let r = self.hand.collision.capsules[3 * d + k].radius;
        -self.gap(self.cores(posture, m, d)[k], r, 0.0).min(0.0)
    }

    /// The gap of segment `k`'s sensor (its pad) to the object, up to
    /// [`LOOK_AHEAD_M`]; for a segment known to be outside.
    fn pad_gap(&self, posture: &Posture, m: &Affine3A, d: usize, k: usize) -> f32 {
        let cap = &self.hand.collision.capsules[3 * d + k];
        let s = &self.hand.sensors[cap.anchor];
        let pose = self.hand.forward(posture);
        let c = m.transform_point3(self.hand.sensor_center(s, &pose));
        self.gap([c, c], s.radius, LOOK_AHEAD_M)
    }

    /// Lays segment `k` (1 or 2) of digit `d` on the object when it touches beyond its
    /// pad: a pad pressed by its tip end rolls about it until it lies on the surface.
    /// The joint before the segment flexes a little, bringing the segment's joint
    /// down, and the segment's own joint extends until it presses no more than
    /// allowed; kept while the pad's gap shrinks and nothing else reaches in.
    fn settle(&self, posture: &mut Posture, m: &Affine3A, d: usize, k: usize) {
        let (jp, jk) = (3 * d + k - 1, 3 * d + k);
        let r = self.hand.collision.capsules[jk].radius;
        let mut gap = self.pad_gap(posture, m, d, k);
        for _ in 0..SETTLE_STEPS {
            if gap <= SETTLE_PAD_GAP_M {
                return;
            }
            // Touching beyond the pad (towards the segment's far end)?
            let core = self.cores(posture, m, d)[k];
            let Some(p) = self.surface.proximity(Core::Segment(core), r + TOUCH_M) else {
                return;
            };
            let t = (p.on_core - core[0]).dot(core[1] - core[0]) / (core[1] - core[0]).length_squared().max(1e-12);
            if t < 0.55 {
                return;
            }
            let mut trial = *posture;
            let (c, _, hi) = self.hand.flexion(&trial, jp);
            let step = SETTLE_STEP_RAD.min(hi - c);
            if step <= 1e-6 {
                return;
            }
            self.hand.flex(&mut trial, jp, step);
            for _ in 0..16 {
                if self.press_depth(&trial, m, d, k) <= self.press {
                    break;
                }
                let (c, lo, _) = self.hand.flexion(&trial, jk);
                let back = (0.5 * step).min(c - lo.max(0.0));
                if back <= 1e-6 {
                    return;
                }
                self.hand.flex(&mut trial, jk, -back);
            }
            let pressing = (k - 1..3).any(|kk| self.press_depth(&trial, m, d, kk) > self.press + 1e-4);
            let g = self.pad_gap(&trial, m, d, k);
            if pressing || g >= gap {
                return;
            }
            *posture = trial;
            gap = g;
        }
    }

    fn close_digit(&self, posture: &mut Posture, m: &Affine3A, d: usize) -> bool {
        let v = speeds(d);
        let radii: [f32; 3] = std::array::from_fn(|k| self.hand.collision.capsules[3 * d + k].radius);
        // The first joint that still moves: segments before it have touched.
        let mut first = 0;
        let mut touched = false;
        for _ in 0..MAX_STEPS {
            if first > 2 {
                break;
            }
            let cores = self.cores(posture, m, d);
            let gaps: Vec<f32> = (first..3).map(|k| self.gap(cores[k], radii[k], LOOK_AHEAD_M)).collect();
            if let Some(k) = (first..3).find(|&k| gaps[k - first] <= TOUCH_M - self.press) {
                touched = true;
                first = k + 1;
                continue;
            }
            let gap = gaps.iter().copied().fold(f32::INFINITY, f32::min);
            // How fast any point of the moving segments goes: a rotation of joint j by
            // dt moves a point at most its distance from j times dt, and every point
            // beyond j lies within the chain's length (plus a radius) of it.
            let mut lever = 0.0;
            let mut speed = 0.0;
            for k in (first..3).rev() {
                let [a, b] = cores[k];
                lever += (b - a).length();
                let (c, _, hi) = self.hand.flexion(posture, 3 * d + k);
                if c < hi - 1e-6 {
                    speed += v[k] * (lever + radii.iter().copied().fold(0.0, f32::max));
                }
            }
            if speed <= 0.0 {
                break;
            }
            let dt = ((gap + self.press - 0.5 * TOUCH_M) / speed).max(0.0);
            let mut moved = false;
            for k in first..3 {
                let (c, _, hi) = self.hand.flexion(posture, 3 * d + k);
                let step = (v[k] * dt).min(hi - c);
                if step > 1e-7 {
                    self.hand.flex(posture, 3 * d + k, step);
                    moved = true;
                }
            }
            if !moved {
                break;
            }
        }
        touched
    }
}

/// Where the fingers start closing from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    /// The posture the search found.
    #[default]
    AsFound,
    /// The four fingers straightened first (no flexion; abduction and the thumb as
    /// found), so that the hand approaches with the palm open and the fingers then
    /// wrap: GraspIt!'s open, approach, close.
    OpenFingers,
}

/// `posture` with the four fingers' flexion taken out.
fn open_fingers(hand: &Hand, posture: &Posture) -> Posture {
    let mut p = *posture;
    for j in 0..12 {
        let (c, _, _) = hand.flexion(&p, j);
        hand.flex(&mut p, j, -c);
    }
    p
}

/// Clears and closes a grasp on the object (see the module notes), starting from the
/// posture found or with the fingers open ([`Start`]): the closed posture, the wrist
/// (backed away if it had to be) and what was done. `surface` may be a simplified
/// proxy of the object that deviates from it by up to `deviation_m` (0 for the object
/// itself): segments then press that much shallower, so that on the object they still
/// press no deeper than [`PRESS_SHARE`] of the allowance.
pub fn close(
    surface: &Surface,
    deviation_m: f32,
    hand: &Hand,
    posture: &Posture,
    wrist: &WristPose,
    config: &MetricConfig,
    start: Start,
) -> (Posture, WristPose, Closing) {
    let c = Closer {
        surface,
        hand,
        press: (PRESS_SHARE * config.penetration_allowance_m - deviation_m).max(0.0),
    };
    let mut p = match start {
        Start::AsFound => *posture,
        Start::OpenFingers => open_fingers(hand, posture),
    };
    let mut w = *wrist;
    let mut out = Closing {
        start,
        ..Closing::default()
    };
    // 1. Clear: extend digits, then back the wrist away while anything reaches in.
    let mut clear = [false; 5];
    for _ in 0..=MAX_RETREATS {
        let m = w.matrix();
        for (d, ok) in clear.iter_mut().enumerate() {
            if !*ok {
                *ok = c.open(&mut p, &m, d);
            }
        }
        let depth = (0..5)
            .filter(|&d| !clear[d])
            .map(|d| c.digit_depth(&p, &m, d))
            .fold(c.palm_depth(&m), f32::max);
        if depth <= 0.0 {
            break;
        }
        let back = m.transform_vector3(Vec3::Z).normalize_or_zero() * (depth + TOUCH_M);
        w.translation += back;
        out.retreat_m += back.length();
        clear = [false; 5];
    }
    out.opened = (0..5)
        .filter(|&d| (0..3).any(|k| c.hand.flexion(&p, 3 * d + k).0 < c.hand.flexion(posture, 3 * d + k).0 - 1e-6))
        .count() as u32;
    // 2. Approach along the palm's normal until something touches.
    if let Some(moved) = c.approach(&p, &mut w) {
        out.approach_m = moved;
    }
    // 3. Close every digit.
    let m = w.matrix();
    for d in 0..5 {
        if c.close(&mut p, &m, d) {
            out.touching += 1;
        }
    }
    out.flexion_change_rad = (0..p.len() / 3)
        .map(|j| {
            let a = hand.joints[j].axes.flexion;
            (joint_rotation(&p, j) - joint_rotation(posture, j)).dot(a).abs()
        })
        .sum();
    (p, w, out)
}
