//! Closing the hand, after the search, as a person would (in the manner of GraspIt!'s
//! autoGrasp): first nothing may be inside the object, then the hand closes as a whole
//! until each digit touches, its joints moving together as a human hand's do, and
//! never past what the grasp space calls natural.
//!
//! 1. **Clear.** A digit whose capsules reach into the object opens along its
//!    synergy, a few degrees at a time, at most until no joint of it is flexed; if the
//!    palm, or an open digit, still reaches in, the wrist backs away along the back of
//!    the hand.
//! 2. **Approach.** The hand moves along the palm's normal until a part touches (from
//!    [`Start::OpenFingers`], the open hand, the palm leads: the power grasp's palm
//!    on the object).
//! 3. **Close.** Every digit flexes at once along its [`Synergy`] (a finger's PIP with
//!    its MCP, the DIP at a quarter of their rate, as captured hands close, the
//!    fingers converging as they flex; the thumb opposing), by *conservative
//!    advancement*: every step is as long as the nearest digit's gap to the object
//!    over a bound on how fast any of its points moves, so no step passes through the
//!    object. When a segment touches (gap within [`TOUCH_M`]) its joint and those
//!    before it stop and the joints beyond go on, until the tip's segment touches,
//!    every joint reaches its limit, or the steps run out; a DIP never flexes more
//!    than its PIP allows ([`DIP_PER_PIP`] and [`DIP_SLACK_RAD`]: the two are coupled
//!    in a human finger).
//!    A step that would take the posture out of the model's full density
//!    ([`GraspSpace::is_natural`]) is not taken: closing stays natural. A finger that
//!    touches nothing then curls on to its neighbours' flexion, until it touches or
//!    would enter the object: never straight while the others wrap.
//!
//! Self-collision (a finger against another, or against the palm) is not modelled.

use glam::{Affine3A, Vec3};

use crate::hand::anthropometry::DIP_PER_PIP;
use crate::hand::collision::{Core, segment_of};
use crate::hand::posture::joint as joint_rotation;
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::Surface;
use crate::metric::MetricConfig;
use crate::space::GraspSpace;

/// A part touches when its surface's gap to the object is at most this (metres).
pub const TOUCH_M: f32 = 0.0005;
/// How far a closing segment presses into the object, as a share of the penetration
/// allowance: the pad compressing, within what the metric allows.
pub const PRESS_SHARE: f32 = 0.6;
/// How far (metres) a closing step looks for the object: a digit farther away
/// advances as if it were this far.
pub const LOOK_AHEAD_M: f32 = 0.01;
/// Steps the hand may take closing (or approaching).
pub const MAX_STEPS: usize = 120;
/// Flexion given up per step when a digit extends to clear the object (radians).
pub const OPEN_STEP_RAD: f32 = 0.05;
/// A finger's DIP flexes at most [`DIP_PER_PIP`] of its PIP's flexion plus this
/// (radians): the distal joint follows the middle one (Rijpkema & Girard 1991), with
/// a little play.
pub const DIP_SLACK_RAD: f32 = 0.03;
/// The fingers beside each finger (posture order: index, middle, pinky, ring).
const NEIGHBOURS: [&[usize]; 4] = [&[1], &[0, 3], &[3], &[1, 2]];
/// How far a finger that touched nothing curls per step, in units of its synergy
/// (radians of MCP flexion): a fingertip moves at most about 2 mm a step.
pub const CURL_STEP_RAD: f32 = 0.02;
/// Wrist retreats at most.
pub const MAX_RETREATS: usize = 12;
/// How far the hand may approach the object along the palm's normal (metres).
pub const MAX_APPROACH_M: f32 = 0.05;

/// How each digit closes: per unit of closing, how far each of its three joints'
/// rotations move (an exponential-map change per joint, radians), so that the joints
/// move together in the ratios of a human hand's closing rather than one at a time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Synergy {
    pub digits: [[Vec3; 3]; 5],
}

/// Per radian of finger MCP flexion, the PIP's and the DIP's: the PIP flexes with the
/// MCP at the same rate and the DIP at a quarter of it, the coupling captured hands
/// show (DexYCB's 376 captured grasps flex the MCPs 13-35 degrees, the PIPs 30-40 and
/// the DIPs about 0.35 of the PIP; the rates were chosen while measuring against
/// them: see `docs/synthesis.md`).
pub const FINGER_RATES: [f32; 3] = [1.0, 1.0, 0.25];
/// The thumb's opposition, per radian of CMC flexion: CMC abduction (anteposition) and
/// twist (a negative twist pronates the thumb, turning its pad to the fingers), then
/// MCP and IP flexion (Kapandji: opposition is flexion, anteposition and pronation of
/// the first metacarpal). Captured hands close the thumb mostly at the CMC and the IP,
/// the MCP staying near its rest rotation (DexYCB: MCP flexion -15 degrees, spread 8;
/// chosen while measuring against it).
pub const THUMB_RATES: [f32; 5] = [1.0, 0.2, -0.4, 0.1, 0.3];

impl Synergy {
    /// The human coupling of `hand`'s own joints (see [`FINGER_RATES`] and
    /// [`THUMB_RATES`]): each finger's MCP also turns it towards the middle finger as
    /// it flexes, by its rest angle from the middle finger per right angle of flexion
    /// (flexed fingers converge, their tips meeting near the base of the thumb).
    pub fn human(hand: &Hand) -> Synergy {
        let middle = hand.joints[3].axes.twist;
        Synergy {
            digits: std::array::from_fn(|d| {
                let j = |k: usize| &hand.joints[3 * d + k].axes;
                if d == 4 {
                    let [f, a, t, mcp, ip] = THUMB_RATES;
                    return [
                        j(0).flexion * f + j(0).abduction * a + j(0).twist * t,
                        j(1).flexion * mcp,
                        j(2).flexion * ip,
                    ];
                }
                let axes = j(0);
                // The finger's angle from the middle finger about its abduction axis.
                let fan = middle
                    .cross(axes.twist)
                    .dot(axes.abduction)
                    .atan2(middle.dot(axes.twist));
                let converge = -fan / std::f32::consts::FRAC_PI_2;
                [
                    axes.flexion * FINGER_RATES[0] + axes.abduction * converge,
                    j(1).flexion * FINGER_RATES[1],
                    j(2).flexion * FINGER_RATES[2],
                ]
            }),
        }
    }

    /// Joint `k` of digit `d`'s flexion per unit of closing (radians).
    fn flexion_rate(&self, hand: &Hand, d: usize, k: usize) -> f32 {
        self.digits[d][k].dot(hand.joints[3 * d + k].axes.flexion)
    }

    /// Moves digit `d` back along its synergy by `step` units, a finger's joints no
    /// straighter than the reaching hand's ([`OPEN_FINGER_DEG`]: a finger is never
    /// opened flat), the thumb's no joint past straight; whether anything moved.
    pub fn extend(&self, hand: &Hand, posture: &mut Posture, d: usize, step: f32) -> bool {
        let mut moved = false;
        for k in 0..3 {
            let rate = self.flexion_rate(hand, d, k);
            let floor = if d < 4 { OPEN_FINGER_DEG[k].to_radians() } else { 0.0 };
            let (c, _, _) = hand.flexion(posture, 3 * d + k);
            if rate <= 1e-6 || c <= floor {
                continue;
            }
            let t = step.min((c - floor) / rate);
            if t > 0.0 {
                add_joint(posture, 3 * d + k, -self.digits[d][k] * t);
                moved = true;
            }
        }
        moved
    }

    /// Moves digit `d` on along its synergy by `step` units, each joint within its
    /// range of motion (a DIP within its PIP's coupling); whether anything moved.
    pub fn flex(&self, hand: &Hand, posture: &mut Posture, d: usize, step: f32) -> bool {
        let mut moved = false;
        for k in 0..3 {
            let rate = self.flexion_rate(hand, d, k);
            if rate <= 1e-6 {
                continue;
            }
            let (c, _, hi) = hand.flexion(posture, 3 * d + k);
            let hi = coupled_limit(hand, posture, d, k, hi);
            let t = step.min((hi - c) / rate).max(0.0);
            if t > 1e-7 {
                add_joint(posture, 3 * d + k, self.digits[d][k] * t);
                moved = true;
            }
        }
        moved
    }
}

/// Joint `k` of digit `d`'s flexion limit `hi`, a finger's DIP held within its PIP's
/// coupling ([`DIP_PER_PIP`] plus [`DIP_SLACK_RAD`]).
fn coupled_limit(hand: &Hand, posture: &Posture, d: usize, k: usize, hi: f32) -> f32 {
    if d < 4 && k == 2 {
        hi.min(hand.flexion(posture, 3 * d + 1).0 * DIP_PER_PIP + DIP_SLACK_RAD)
    } else {
        hi
    }
}

fn add_joint(posture: &mut Posture, j: usize, delta: Vec3) {
    for i in 0..3 {
        posture[3 * j + i] += delta[i];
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
    /// Whether closing stopped where the posture would have left the model's natural
    /// postures (rather than at contacts and joint limits).
    pub held_natural: bool,
    /// Where the fingers started from.
    pub start: Start,
}

struct Closer<'a> {
    surface: &'a Surface,
    hand: &'a Hand,
    synergy: &'a Synergy,
    /// Closing keeps the posture natural: no step leaves this model's full density.
    space: Option<&'a GraspSpace>,
    /// How far a segment presses in (metres).
    press: f32,
}

impl Closer<'_> {
    /// Whether a step from `from` to `to` keeps the posture natural: `to` inside the
    /// model's natural region, or at least no less natural than `from` (a posture
    /// outside may move back in). Always, without a model.
    fn natural(&self, from: &Posture, to: &Posture) -> bool {
        self.space
            .is_none_or(|s| s.is_natural(to) || s.full_log_density(to) >= s.full_log_density(from))
    }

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

    /// Extends digit `d` along its synergy until it is clear or straight (no joint
    /// flexed); whether it is clear.
    fn open(&self, posture: &mut Posture, m: &Affine3A, d: usize) -> bool {
        for _ in 0..64 {
            if self.digit_depth(posture, m, d) <= 0.0 {
                return true;
            }
            if !self.synergy.extend(self.hand, posture, d, OPEN_STEP_RAD) {
                return false;
            }
        }
        self.digit_depth(posture, m, d) <= 0.0
    }

    /// Closes every digit at once along the synergy, one common step of closing at a
    /// time (as long as the nearest digit allows), so that the hand closes as a whole
    /// until each digit touches; a digit's joints stop as its segments touch, the
    /// joints beyond go on. With `revert_untouched`, digits that touch nothing go back
    /// to where they started. Which digits touch, and whether the natural region
    /// stopped the closing.
    fn close_together(&self, posture: &mut Posture, m: &Affine3A, revert_untouched: bool) -> ([bool; 5], bool) {
        let start = *posture;
        let mut first = [0usize; 5];
        let mut touched = [false; 5];
        let mut stopped = [false; 5];
        let mut held = false;
        for _ in 0..MAX_STEPS {
            let mut dt = f32::INFINITY;
            let mut plans: Vec<(usize, [bool; 3])> = Vec::new();
            for d in 0..5 {
                if stopped[d] || first[d] > 2 {
                    continue;
                }
                let dir = self.synergy.digits[d];
                let rate: [f32; 3] = std::array::from_fn(|k| self.synergy.flexion_rate(self.hand, d, k));
                let radii: [f32; 3] = std::array::from_fn(|k| self.hand.collision.capsules[3 * d + k].radius);
                let cores = self.cores(posture, m, d);
                let gaps: Vec<f32> = (first[d]..3)
                    .map(|k| self.gap(cores[k], radii[k], LOOK_AHEAD_M))
                    .collect();
                if let Some(k) = (first[d]..3).find(|&k| gaps[k - first[d]] <= TOUCH_M - self.press) {
                    touched[d] = true;
                    first[d] = k + 1;
                    continue;
                }
                let gap = gaps.iter().copied().fold(f32::INFINITY, f32::min);
                let moving: [bool; 3] = std::array::from_fn(|k| {
                    let (c, _, hi) = self.hand.flexion(posture, 3 * d + k);
                    k >= first[d] && rate[k] > 1e-6 && c < hi - 1e-6
                });
                let mut lever = 0.0;
                let mut speed = 0.0;
                for k in (first[d]..3).rev() {
                    let [a, b] = cores[k];
                    lever += (b - a).length();
                    if moving[k] {
                        speed += dir[k].length() * (lever + radii.iter().copied().fold(0.0, f32::max));
                    }
                }
                if speed <= 0.0 {
                    stopped[d] = true;
                    continue;
                }
                dt = dt.min(((gap + self.press - 0.5 * TOUCH_M) / speed).max(1e-4));
                plans.push((d, moving));
            }
            if plans.is_empty() {
                break;
            }
            // Each digit's step; then as many of them together as keep the posture
            // natural, the least harmful first. A digit whose step cannot be taken
            // stops there: the model holds it back.
            let steps: Vec<(usize, Posture)> = plans
                .iter()
                .filter_map(|&(d, moving)| {
                    let mut next = *posture;
                    let mut moved = false;
                    for k in 0..3 {
                        if !moving[k] {
                            continue;
                        }
                        let rate = self.synergy.flexion_rate(self.hand, d, k);
                        let (c, _, hi) = self.hand.flexion(&next, 3 * d + k);
                        let hi = coupled_limit(self.hand, &next, d, k, hi);
                        let t = dt.min((hi - c) / rate).max(0.0);
                        if t > 1e-7 {
                            add_joint(&mut next, 3 * d + k, self.synergy.digits[d][k] * t);
                            moved = true;
                        }
                    }
                    if !moved {
                        stopped[d] = true;
                    }
                    moved.then_some((d, next))
                })
                .collect();
            if steps.is_empty() {
                break;
            }
            let mut order: Vec<(usize, Posture, f64)> = steps
                .into_iter()
                .map(|(d, next)| {
                    let score = self.space.map_or(0.0, |s| s.full_log_density(&next));
                    (d, next, score)
                })
                .collect();
            order.sort_by(|a, b| b.2.total_cmp(&a.2));
            let mut next = *posture;
            let mut any = false;
            for (d, step, _) in order {
                let mut trial = next;
                trial[9 * d..9 * d + 9].copy_from_slice(&step[9 * d..9 * d + 9]);
                if self.natural(posture, &trial) {
                    next = trial;
                    any = true;
                } else {
                    stopped[d] = true;
                    held = true;
                }
            }
            if !any {
                break;
            }
            *posture = next;
        }
        for d in 0..5 {
            if !touched[d] && revert_untouched {
                posture[9 * d..9 * d + 9].copy_from_slice(&start[9 * d..9 * d + 9]);
            }
        }
        self.curl_untouched(posture, m, &touched);
        (touched, held)
    }

    /// A finger's flexion: its MCP's, PIP's and DIP's together (radians).
    fn finger_flexion(&self, posture: &Posture, d: usize) -> f32 {
        (0..3).map(|k| self.hand.flexion(posture, 3 * d + k).0).sum()
    }

    /// Brings each finger that touched nothing to rest curled as its neighbours are
    /// (the mean flexion of the touching fingers beside it, else of every touching
    /// finger), along its synergy, until it touches, would enter the object or would
    /// leave the model's natural postures: captured hands almost never hold a finger
    /// straight while the others wrap.
    fn curl_untouched(&self, posture: &mut Posture, m: &Affine3A, touched: &[bool; 5]) {
        for d in 0..4 {
            if touched[d] {
                continue;
            }
            let beside: &[usize] = &NEIGHBOURS[d];
            let mut near: Vec<usize> = beside.iter().copied().filter(|&n| touched[n]).collect();
            if near.is_empty() {
                near = (0..4).filter(|&n| touched[n]).collect();
            }
            if near.is_empty() {
                continue;
            }
            let target = near.iter().map(|&n| self.finger_flexion(posture, n)).sum::<f32>() / near.len() as f32;
            for _ in 0..MAX_STEPS {
                if self.finger_flexion(posture, d) >= target {
                    break;
                }
                let mut next = *posture;
                if !self.synergy.flex(self.hand, &mut next, d, CURL_STEP_RAD)
                    || self.digit_depth(&next, m, d) > 0.0
                    || !self.natural(posture, &next)
                {
                    break;
                }
                *posture = next;
                let cores = self.cores(posture, m, d);
                let touching = (0..3).any(|k| {
                    self.gap(cores[k], self.hand.collision.capsules[3 * d + k].radius, LOOK_AHEAD_M) <= TOUCH_M
                });
                if touching {
                    break;
                }
            }
        }
    }
}

/// Where the fingers start closing from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Start {
    /// The posture the search found.
    #[default]
    AsFound,
    /// Every digit opened first along its synergy (no joint flexed), the hand then
    /// brought along the palm's normal until the palm touches, and the digits closed
    /// around the object: GraspIt!'s open, approach, close, the palm to the object as
    /// a power grasp has it.
    OpenFingers,
}

/// The open hand of a reach to grasp: each finger's MCP, PIP and DIP flexed by these
/// (degrees), curled a little as a reaching hand is (captured hands hold almost no
/// finger straight; a finger that clears the object opens no further than this); the
/// thumb's CMC flexed, abducted and twisted by these, opposed as the captured grasps
/// of DexYCB hold it (43, 18 and -32 degrees on average), its MCP and IP flexed by
/// these on top of their captured rest rotation
/// ([`crate::space::synthetic::Calibration::thumb_rest_deg`]).
pub const OPEN_FINGER_DEG: [f32; 3] = [10.0, 15.0, 5.0];
pub const OPEN_THUMB_DEG: [f32; 5] = [40.0, 18.0, -32.0, 0.0, 0.0];

/// `posture` with the hand opened for a power grasp's reach: every finger opened
/// along its synergy until no joint of it is flexed (its spread kept) and then flexed
/// a little, as a reaching hand is ([`OPEN_FINGER_DEG`]), the thumb opposed
/// ([`OPEN_THUMB_DEG`]), so that the palm leads the approach from a posture the
/// model knows.
fn open_hand(hand: &Hand, synergy: &Synergy, posture: &Posture) -> Posture {
    let mut p = *posture;
    for d in 0..4 {
        for k in 0..3 {
            let j = 3 * d + k;
            let rate = synergy.flexion_rate(hand, d, k);
            let (c, _, _) = hand.flexion(&p, j);
            if rate > 1e-6 && c > 0.0 {
                add_joint(&mut p, j, -synergy.digits[d][k] * (c / rate));
            }
        }
    }
    for d in 0..4 {
        for (k, deg) in OPEN_FINGER_DEG.iter().enumerate() {
            add_joint(
                &mut p,
                3 * d + k,
                hand.joints[3 * d + k].axes.flexion * deg.to_radians(),
            );
        }
    }
    let [flex, abduct, twist, mcp, ip] = OPEN_THUMB_DEG.map(f32::to_radians);
    let cmc = &hand.joints[12].axes;
    let r = cmc.flexion * flex + cmc.abduction * abduct + cmc.twist * twist;
    p[36..39].copy_from_slice(&r.to_array());
    p[39..45].fill(0.0);
    let rest = crate::space::synthetic::CALIBRATION.thumb_rest_deg;
    for (k, (j, flex)) in [(13, mcp), (14, ip)].into_iter().enumerate() {
        let a = &hand.joints[j].axes;
        let [f, ab, tw] = rest[k].map(f32::to_radians);
        add_joint(&mut p, j, a.flexion * (flex + f) + a.abduction * ab + a.twist * tw);
    }
    p
}

/// Clears and closes a grasp on the object (see the module notes), starting from the
/// posture found or with the fingers open ([`Start`]): the closed posture, the wrist
/// (backed away if it had to be) and what was done. `surface` may be a simplified
/// proxy of the object that deviates from it by up to `deviation_m` (0 for the object
/// itself): segments then press that much shallower, so that on the object they still
/// press no deeper than [`PRESS_SHARE`] of the allowance.
#[allow(clippy::too_many_arguments)]
pub fn close(
    surface: &Surface,
    deviation_m: f32,
    hand: &Hand,
    synergy: &Synergy,
    space: Option<&GraspSpace>,
    posture: &Posture,
    wrist: &WristPose,
    config: &MetricConfig,
    start: Start,
) -> (Posture, WristPose, Closing) {
    let c = Closer {
        surface,
        hand,
        synergy,
        space,
        press: (PRESS_SHARE * config.penetration_allowance_m - deviation_m).max(0.0),
    };
    let mut p = match start {
        Start::AsFound => *posture,
        Start::OpenFingers => open_hand(hand, synergy, posture),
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
    // 2. Approach along the palm's normal until something touches (the open hand:
    // the palm leads).
    if let Some(moved) = c.approach(&p, &mut w) {
        out.approach_m = moved;
    }
    // 3. Close the hand. Digits that touch nothing go back to where the search had
    // them, or from the open hand stay where closing left them.
    let m = w.matrix();
    let touched;
    (touched, out.held_natural) = c.close_together(&mut p, &m, start == Start::AsFound);
    out.touching = touched.iter().filter(|&&t| t).count() as u32;
    out.flexion_change_rad = (0..p.len() / 3)
        .map(|j| {
            let a = hand.joints[j].axes.flexion;
            (joint_rotation(&p, j) - joint_rotation(posture, j)).dot(a).abs()
        })
        .sum();
    (p, w, out)
}
