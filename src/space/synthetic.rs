//! Synthetic demonstrations: a seeded generator of reach-to-grasp closing and opening
//! sequences for the six Schlesinger grasp types. **They are synthetic**, not
//! recorded: each type's held grasp is built from published descriptions and figures
//! of human grasping (see [`held`]: Napier's power and precision grips, Kapandji's
//! opposition and convergence, Hume's and Bain's functional ranges, Rijpkema &
//! Girard's DIP-PIP coupling), then re-balanced between the knuckles and the finger
//! joints by one stated calibration ([`Calibration`]); the shipped default models are
//! trained from them, so the program works out of the box without any licensed data.
//!
//! A trial draws an object size between the type's large and small object, lets each
//! finger conform to it on its own, varies every angle as human grasps vary, then
//! moves from an open hand to the grasp along a minimum-jerk profile (Flash & Hogan
//! 1985), holds it with a small tremor, and opens partway. Every angle is kept inside
//! the hand's ranges of motion.

use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::import::{Demonstrations, ImportReport};
use crate::hand::anthropometry::DIP_PER_PIP;
use crate::hand::{Hand, JOINT_COUNT, POSTURE_LEN, Posture};

/// The six grasp types of Schlesinger's taxonomy (1919), as used by the paper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GraspType {
    Cylindrical,
    Tip,
    Hook,
    Palmar,
    Spherical,
    Lateral,
}

impl GraspType {
    pub const ALL: [GraspType; 6] = [
        GraspType::Cylindrical,
        GraspType::Tip,
        GraspType::Hook,
        GraspType::Palmar,
        GraspType::Spherical,
        GraspType::Lateral,
    ];

    /// The type named `name`, if any.
    pub fn from_name(name: &str) -> Option<GraspType> {
        GraspType::ALL.into_iter().find(|t| t.name() == name)
    }

    /// The roles of the antagonistic pairs this type uses, the pairs that score it
    /// ([`crate::space::scoring_hand`]): a power grasp presses the object against the
    /// palm and wraps it with the thumb; a pad grasp opposes the thumb's pad to the
    /// fingers' (a tip pinch is not scored on the palm); a lateral pinch presses the
    /// thumb's pad on the side of the index; a hook holds against the fingers and palm.
    pub fn roles(self) -> &'static [&'static str] {
        match self {
            GraspType::Cylindrical => &[
                "thumb wrap",
                "thenar opposition",
                "palm opposition",
                "thumb-palm opposition",
            ],
            GraspType::Spherical => &["pad opposition", "thumb wrap", "thenar opposition", "palm opposition"],
            GraspType::Hook => &["palm opposition"],
            GraspType::Palmar | GraspType::Tip => &["pad opposition"],
            GraspType::Lateral => &["side opposition", "thenar opposition"],
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            GraspType::Cylindrical => "cylindrical",
            GraspType::Tip => "tip",
            GraspType::Hook => "hook",
            GraspType::Palmar => "palmar",
            GraspType::Spherical => "spherical",
            GraspType::Lateral => "lateral",
        }
    }
}

/// A type's held grasp, as it varies with the object's size: per finger (index,
/// middle, pinky, ring — posture order) the MCP and PIP flexion on a large object and
/// on a small one, and the thumb's CMC flexion, abduction and twist, MCP and IP
/// flexion on each. Degrees. A trial's grasp lies between the two (see [`trial`]).
struct Held {
    fingers: [[[f32; 2]; 2]; 4],
    thumb: [[f32; 5]; 2],
}

/// The types' held grasps. Where the numbers come from:
/// - **power grasps** (cylindrical, spherical) flex the fingers mostly at the MCP, the
///   IP joints less: fingers wrapped round an object with the palm against it, each
///   phalanx resting on it (Napier 1956, *The prehensile movements of the human
///   hand*: the power grip's fingers flexed round the object against the palm's
///   counter-pressure); a spherical grasp less than a cylindrical one;
/// - **pad grasps** (palmar, tip) flex the MCP with the IP joints nearly extended
///   (palmar) or rounded into an O between thumb and index (tip), the other fingers
///   following (Napier's precision grip: the object pinched between the pads of the
///   fingers and the opposed thumb);
/// - **hook**: the IP joints flexed, the MCP nearly straight, the thumb idle;
/// - **lateral**: the fingers curled, the thumb's pad against the side of the index;
/// - the **thumb opposes** in every type but hook and lateral: its metacarpal flexed,
///   abducted in front of the palm (anteposition) and pronated (a negative twist turns
///   the pad towards the fingers; Kapandji, *The Physiology of the Joints*, vol. 1:
///   opposition is flexion, anteposition and pronation of the first metacarpal);
/// - the MCPs of power grasps and the thumb's MCP and IP in the range of the grasps of
///   daily life (Hume et al. 1990, *J Hand Surg* 15A:240, functional flexion on
///   average MCP 61, thumb MCP 21 and IP 18 degrees; Bain et al. 2015, *J Hand Surg
///   Eur* 40:406, functional MCP flexion 19 to 71 degrees).
///
/// The DIP follows the PIP ([`DIP_PER_PIP`]) and flexing fingers converge (see
/// [`convergence`]); neither is written per type. [`CALIBRATION`] then moves flexion
/// from the finger joints to the knuckles, for every type but the hook (which is
/// its flexed finger joints and straight knuckles, and is kept out of the general
/// model: a hook holds against one direction, it is not the grasp of an object in
/// the hand that the general model is for).
fn held(t: GraspType) -> Held {
    match t {
        GraspType::Cylindrical => Held {
            fingers: [
                [[55.0, 35.0], [85.0, 65.0]],
                [[56.0, 36.0], [86.0, 66.0]],
                [[58.0, 38.0], [88.0, 68.0]],
                [[57.0, 37.0], [87.0, 67.0]],
            ],
            thumb: [[35.0, 40.0, -15.0, 15.0, 10.0], [45.0, 45.0, -20.0, 25.0, 25.0]],
        },
        GraspType::Spherical => Held {
            fingers: [
                [[45.0, 25.0], [70.0, 50.0]],
                [[46.0, 26.0], [72.0, 52.0]],
                [[48.0, 28.0], [74.0, 54.0]],
                [[47.0, 27.0], [73.0, 53.0]],
            ],
            thumb: [[35.0, 45.0, -15.0, 15.0, 10.0], [45.0, 50.0, -20.0, 25.0, 20.0]],
        },
        GraspType::Hook => Held {
            fingers: [
                [[10.0, 60.0], [20.0, 85.0]],
                [[10.0, 65.0], [20.0, 90.0]],
                [[12.0, 65.0], [22.0, 90.0]],
                [[12.0, 65.0], [22.0, 90.0]],
            ],
            thumb: [[5.0, 15.0, 0.0, 5.0, 5.0], [5.0, 15.0, 0.0, 5.0, 5.0]],
        },
        GraspType::Palmar => Held {
            fingers: [
                [[30.0, 10.0], [55.0, 25.0]],
                [[32.0, 12.0], [57.0, 27.0]],
                [[35.0, 15.0], [60.0, 30.0]],
                [[34.0, 14.0], [59.0, 29.0]],
            ],
            thumb: [[40.0, 45.0, -20.0, 10.0, 5.0], [50.0, 50.0, -25.0, 20.0, 10.0]],
        },
        GraspType::Tip => Held {
            fingers: [
                [[35.0, 30.0], [50.0, 55.0]],
                [[40.0, 35.0], [60.0, 60.0]],
                [[45.0, 40.0], [65.0, 65.0]],
                [[42.0, 38.0], [62.0, 62.0]],
            ],
            thumb: [[45.0, 45.0, -25.0, 15.0, 10.0], [55.0, 50.0, -30.0, 25.0, 20.0]],
        },
        GraspType::Lateral => Held {
            fingers: [
                [[55.0, 55.0], [70.0, 75.0]],
                [[60.0, 60.0], [75.0, 80.0]],
                [[65.0, 65.0], [80.0, 85.0]],
                [[62.0, 62.0], [78.0, 82.0]],
            ],
            thumb: [[10.0, 0.0, 0.0, 15.0, 15.0], [15.0, 5.0, -5.0, 20.0, 25.0]],
        },
    }
}

/// How the textbook table of [`held`] is re-balanced, for every type but the hook, to
/// the proportions of **captured** human grasps. The table's grasps bend the knuckles
/// (MCPs) two to three times as much as captured hands do, their PIPs a little more,
/// their DIPs half as much again as MANO fits of captured hands show, and the table
/// knows nothing of the rest rotation in which a captured thumb's MCP and IP sit (the
/// thumb's pad turned towards the fingers even before it flexes).
///
/// Measured against DexYCB's 376 captured grasps (`../shared/data/dexycb_mano`, the
/// reference `quality --reference` and `tests/tools/check_natural.py` check
/// human-likeness against; their postures are never trained on, and nothing of them
/// is shipped: these numbers, rounded, and [`FINGER_REST_DEG`] are the whole of what
/// was taken from them, each from a mean over all 376 grasps of a joint class, not
/// per grasp or per object; closing's joint rates in `optimize::close` were chosen the
/// same way): the captured grasps flex the finger MCPs 13-35 degrees, the PIPs 30-40
/// and the DIPs about 0.35 of the PIP; the thumb's CMC 43 flexed, 18 abducted, -32 twisted;
/// its MCP sits at (-15, -10, 23) degrees (flexion, abduction, twist about the default
/// hand's axes) and its IP at (25, 18, -19), whatever the grasp (spread 4-8 degrees).
/// The previous calibration was fitted to YCB-Affordance's 367 grasps, posed by people
/// in GraspIt! rather than captured: it bent the knuckles twice as much as the middle
/// joints and lay 16.7 degrees from the captured grasps. The figures this one reaches
/// are in `docs/synthesis.md`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration {
    /// Added to every finger MCP's held flexion of the table (degrees).
    pub mcp_shift_deg: f32,
    /// The share of the table's PIP flexion kept, per finger (posture order: index,
    /// middle, pinky, ring).
    pub pip_share: [f32; 4],
    /// A finger's DIP flexion per degree of its PIP's in a held grasp.
    pub dip_per_pip: f32,
    /// The share of each finger's rest angle from the middle finger that its MCP's
    /// abduction takes back in a held grasp: fingers that grasp lie side by side.
    pub adduction_share: f32,
    /// Added to the thumb's CMC flexion, abduction and twist (degrees).
    pub thumb_cmc_shift_deg: [f32; 3],
    /// The thumb's MCP and IP flexion of the table scaled by these.
    pub thumb_scale: [f32; 2],
    /// The rest rotation of the thumb's MCP and IP (flexion, abduction, twist,
    /// degrees), added to the table's, in the held grasp and in the open hand before it.
    pub thumb_rest_deg: [[f32; 3]; 2],
}

pub const CALIBRATION: Calibration = Calibration {
    mcp_shift_deg: -45.0,
    pip_share: [0.75, 0.8, 0.3, 0.65],
    dip_per_pip: 0.3,
    adduction_share: 0.45,
    thumb_cmc_shift_deg: [10.0, -25.0, -25.0],
    thumb_scale: [0.0, 1.0],
    thumb_rest_deg: [[-15.0, -10.0, 23.0], [5.0, 18.0, -19.0]],
};

/// The rest rotation off each finger joint's flexion axis in captured grasps: per
/// finger (posture order: index, middle, pinky, ring) and joint (MCP, PIP, DIP), the
/// abduction and twist (degrees, about the default hand's axes) in which MANO fits of
/// captured hands hold it whatever the grasp. The MCPs' abduction is not here: fingers
/// lie side by side by [`Calibration::adduction_share`]. Measured against DexYCB's 376
/// captured grasps: the mean of each component, rounded to a degree (their spread over
/// the grasps is 1-5 degrees, against 10-20 for flexion).
pub const FINGER_REST_DEG: [[[f32; 2]; 3]; 4] = [
    [[0.0, -6.0], [3.0, 7.0], [2.0, 7.0]],
    [[0.0, 6.0], [-3.0, 8.0], [3.0, 2.0]],
    [[0.0, 8.0], [2.0, -4.0], [4.0, 15.0]],
    [[0.0, 1.0], [0.0, 6.0], [9.0, 4.0]],
];

/// The open hand of a reach, before the grasp: each finger's MCP and PIP flexion
/// drawn between these (degrees). A reaching hand is curled a little, never flat
/// (captured hands hold almost no finger straight: MCP, PIP and DIP together under
/// 30 degrees in 0.6% of DexYCB's fingers).
pub const OPEN_MCP_DEG: [f32; 2] = [5.0, 15.0];
pub const OPEN_PIP_DEG: [f32; 2] = [12.0, 22.0];

/// The table as it is: the hook's.
const UNCALIBRATED: Calibration = Calibration {
    mcp_shift_deg: 0.0,
    pip_share: [1.0; 4],
    dip_per_pip: DIP_PER_PIP,
    adduction_share: 0.0,
    thumb_cmc_shift_deg: [0.0; 3],
    thumb_scale: [1.0; 2],
    thumb_rest_deg: [[0.0; 3]; 2],
};

/// Each finger's rest angle from the middle finger about its MCP's abduction axis
/// (degrees, positive towards the thumb), from the hand's own joints.
fn fan_deg(hand: &Hand) -> [f32; 4] {
    let middle = hand.joints[3].axes.twist;
    std::array::from_fn(|f| {
        let a = &hand.joints[3 * f].axes;
        middle
            .cross(a.twist)
            .dot(a.abduction)
            .atan2(middle.dot(a.twist))
            .to_degrees()
    })
}

/// The abduction (degrees) that turns a finger towards the middle finger as its MCP
/// flexes: its rest angle from the middle finger per right angle of flexion, so that
/// flexed fingers converge, their tips meeting near the base of the thumb (Kapandji).
fn convergence(fan: f32, mcp: f32) -> f32 {
    -fan * mcp.clamp(0.0, 90.0) / 90.0
}

/// How many trials and frames.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SyntheticConfig {
    pub trials_per_type: usize,
    pub closing_frames: usize,
    pub hold_frames: usize,
    pub opening_frames: usize,
}

impl Default for SyntheticConfig {
    fn default() -> Self {
        SyntheticConfig {
            trials_per_type: 40,
            closing_frames: 20,
            hold_frames: 20,
            opening_frames: 10,
        }
    }
}

/// The description of model sets trained on synthetic demonstrations.
pub const DESCRIPTION: &str = "trained from graspforge's synthetic demonstrations (src/space/synthetic.rs): \
    a general model and one per Schlesinger grasp type";

/// The seed of the shipped default models.
pub const DEFAULT_SEED: u64 = 1;

fn normal(rng: &mut impl Rng) -> f32 {
    // Box-Muller.
    let u: f32 = rng.random_range(f32::EPSILON..1.0);
    let v: f32 = rng.random();
    (-2.0 * u.ln()).sqrt() * (std::f32::consts::TAU * v).cos()
}

/// Anatomical angles (degrees) per joint: [flexion, abduction, twist].
type Angles = [[f32; 3]; JOINT_COUNT];

fn to_posture(hand: &Hand, a: &Angles) -> Posture {
    let mut p = [0f32; POSTURE_LEN];
    for (j, joint) in hand.joints.iter().enumerate() {
        let g = &joint.range;
        let clamp = |v: f32, [lo, hi]: [f32; 2]| v.clamp(lo, hi);
        let [f, ab, t] = [
            clamp(a[j][0], g.flexion),
            clamp(a[j][1], g.abduction),
            clamp(a[j][2], g.twist),
        ];
        let r = joint.axes.flexion * f.to_radians()
            + joint.axes.abduction * ab.to_radians()
            + joint.axes.twist * t.to_radians();
        p[3 * j..3 * j + 3].copy_from_slice(&r.to_array());
    }
    p
}

/// One trial's open and held angles. The object's size is drawn (0: the type's large
/// object, 1: its small one), each finger conforms to it on its own (a share of the
/// way between the two, drawn per finger: objects are not uniform), and every angle
/// varies from trial to trial as human grasps do.
fn trial(t: GraspType, fan: &[f32; 4], rng: &mut impl Rng) -> (Angles, Angles) {
    let h = held(t);
    // A hook is its flexed finger joints and straight knuckles: it stays as the table
    // has it.
    let c = if t == GraspType::Hook {
        &UNCALIBRATED
    } else {
        &CALIBRATION
    };
    let size = rng.random_range(0.0..1.0f32);
    let mut open = [[0f32; 3]; JOINT_COUNT];
    let mut shut = [[0f32; 3]; JOINT_COUNT];
    let spread = rng.random_range(0.0..15.0f32);
    for f in 0..4 {
        let [large, small] = h.fingers[f];
        let k = (size + 0.3 * normal(rng)).clamp(-0.2, 1.2);
        let mcp = large[0] + k * (small[0] - large[0]) + c.mcp_shift_deg + 6.0 * normal(rng);
        let pip = ((large[1] + k * (small[1] - large[1])) * c.pip_share[f] + 6.0 * normal(rng)).max(0.0);
        let adduct = convergence(fan[f], mcp) - fan[f] * c.adduction_share;
        let r = if t == GraspType::Hook {
            [[0.0; 2]; 3]
        } else {
            FINGER_REST_DEG[f]
        };
        shut[3 * f] = [mcp, adduct + 3.0 * normal(rng), r[0][1]];
        shut[3 * f + 1] = [pip, r[1][0], r[1][1]];
        shut[3 * f + 2] = [pip * c.dip_per_pip, r[2][0], r[2][1]];
        // The open hand before the grasp: slightly flexed, the fingers fanned out.
        let pip_o = rng.random_range(OPEN_PIP_DEG[0]..OPEN_PIP_DEG[1]);
        open[3 * f] = [
            rng.random_range(OPEN_MCP_DEG[0]..OPEN_MCP_DEG[1]),
            fan[f] * spread / 30.0 + 2.0 * normal(rng),
            r[0][1],
        ];
        open[3 * f + 1] = [pip_o, r[1][0], r[1][1]];
        open[3 * f + 2] = [pip_o * c.dip_per_pip, r[2][0], r[2][1]];
    }
    let [large, small] = h.thumb;
    let th: [f32; 5] = std::array::from_fn(|i| {
        let v = large[i] + size * (small[i] - large[i]);
        let v = if i < 3 {
            v + c.thumb_cmc_shift_deg[i]
        } else {
            v * c.thumb_scale[i - 3]
        };
        v + 6.0 * normal(rng)
    });
    let [rm, ri] = c.thumb_rest_deg;
    shut[12] = [th[0], th[1], th[2]];
    shut[13] = [th[3] + rm[0], rm[1] + 2.0 * normal(rng), rm[2] + 2.0 * normal(rng)];
    shut[14] = [th[4] + ri[0], ri[1] + 2.0 * normal(rng), ri[2] + 2.0 * normal(rng)];
    open[12] = [
        rng.random_range(0.0..15.0),
        rng.random_range(20.0..40.0),
        rng.random_range(-10.0..0.0),
    ];
    open[13] = [rng.random_range(0.0..10.0) + rm[0], rm[1], rm[2]];
    open[14] = [rng.random_range(0.0..10.0) + ri[0], ri[1], ri[2]];
    (open, shut)
}

/// Generates the demonstrations: every type's trials in [`GraspType::ALL`] order,
/// each trial one sequence, labelled with its type.
pub fn generate(hand: &Hand, config: &SyntheticConfig, seed: u64) -> Demonstrations {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut out = Demonstrations::default();
    let mut seq = 0u32;
    let fan = fan_deg(hand);
    for t in GraspType::ALL {
        for _ in 0..config.trials_per_type {
            let (open, shut) = trial(t, &fan, &mut rng);
            let mut frames: Vec<f32> = (0..config.closing_frames)
                .map(|i| i as f32 / (config.closing_frames.max(2) - 1) as f32)
                .collect();
            frames.extend(std::iter::repeat_n(1.0, config.hold_frames));
            frames.extend((0..config.opening_frames).map(|i| 1.0 - (i + 1) as f32 / config.opening_frames as f32));
            for tau in frames {
                // Minimum jerk (Flash & Hogan 1985).
                let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
                let mut a = [[0f32; 3]; JOINT_COUNT];
                for jt in 0..JOINT_COUNT {
                    for k in 0..3 {
                        a[jt][k] = open[jt][k] + s * (shut[jt][k] - open[jt][k]) + 0.7 * normal(&mut rng);
                    }
                }
                out.postures.push(to_posture(hand, &a));
                out.sequence.push(seq);
                out.labels.push(t.name().to_string());
            }
            seq += 1;
        }
    }
    let mut report = ImportReport::new(std::path::Path::new("synthetic"), "synthetic");
    report.rows_read = out.len();
    report.rows_kept = out.len();
    report.sequences = seq as usize;
    report.notes.push(format!(
        "synthetic demonstrations, seed {seed}: {} trials per type, {} frames each",
        config.trials_per_type,
        config.closing_frames + config.hold_frames + config.opening_frames
    ));
    out.reports.push(report);
    out.not_general = vec![GraspType::Hook.name().to_string()];
    out
}
