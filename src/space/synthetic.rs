//! Synthetic demonstrations: a seeded generator of reach-to-grasp closing and opening
//! sequences for the six Schlesinger grasp types. **They are synthetic**, written from
//! textbook descriptions of the grasps, not recorded; the shipped default models are
//! trained from them, so the program works out of the box without any licensed data.
//!
//! Each type has a closed posture given per joint as anatomical angles (flexion,
//! abduction, twist; degrees). A trial varies it (an aperture factor on every flexion,
//! and per-trial offsets), then moves from an open hand to it along a minimum-jerk
//! profile, holds it with a small tremor, and opens again. Anatomical couplings hold
//! throughout: each finger's DIP flexes about 2/3 of its PIP (Rijpkema & Girard 1991),
//! the thumb's IP follows its MCP. Every angle is kept inside the hand's ranges of
//! motion.

use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::import::{Demonstrations, ImportReport};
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

/// A closed grasp: per finger (index, middle, pinky, ring — posture order) MCP and PIP
/// flexion and MCP abduction, and the thumb's CMC flexion, abduction and twist, MCP
/// and IP flexion. Degrees.
struct Closed {
    fingers: [[f32; 3]; 4],
    thumb: [f32; 5],
}

/// Abduction is positive towards the thumb: fingers held together turn the index
/// slightly ulnar (-) and the ring and little fingers radial (+); spread fingers the
/// other way.
fn closed(t: GraspType) -> Closed {
    match t {
        // Wrapping a cylinder: all fingers flexed around it, together; thumb opposed.
        GraspType::Cylindrical => Closed {
            fingers: [
                [55.0, 65.0, -3.0],
                [58.0, 70.0, 0.0],
                [62.0, 72.0, 6.0],
                [60.0, 72.0, 3.0],
            ],
            thumb: [35.0, 30.0, 20.0, 20.0, 15.0],
        },
        // Pinching with the tips of thumb and index; the other fingers curled away.
        GraspType::Tip => Closed {
            fingers: [
                [48.0, 62.0, 0.0],
                [60.0, 80.0, 0.0],
                [75.0, 95.0, 4.0],
                [70.0, 90.0, 2.0],
            ],
            thumb: [50.0, 25.0, 25.0, 25.0, 35.0],
        },
        // Carrying a handle: fingers hooked at the PIP, MCP nearly straight, thumb idle.
        GraspType::Hook => Closed {
            fingers: [
                [8.0, 85.0, -2.0],
                [8.0, 90.0, 0.0],
                [10.0, 90.0, 4.0],
                [10.0, 90.0, 2.0],
            ],
            thumb: [5.0, 10.0, 0.0, 5.0, 5.0],
        },
        // Pad to pad: thumb against index and middle pads, fingers fairly straight.
        GraspType::Palmar => Closed {
            fingers: [
                [42.0, 25.0, -2.0],
                [45.0, 28.0, 0.0],
                [55.0, 50.0, 3.0],
                [50.0, 40.0, 1.0],
            ],
            thumb: [50.0, 35.0, 20.0, 15.0, 10.0],
        },
        // Holding a ball: fingers spread and curved, thumb opposed and abducted.
        GraspType::Spherical => Closed {
            fingers: [
                [38.0, 45.0, 12.0],
                [40.0, 48.0, 2.0],
                [42.0, 45.0, -18.0],
                [40.0, 46.0, -9.0],
            ],
            thumb: [45.0, 40.0, 20.0, 15.0, 15.0],
        },
        // A key between the thumb pad and the side of the index: fingers curled, thumb adducted.
        GraspType::Lateral => Closed {
            fingers: [
                [65.0, 80.0, -4.0],
                [70.0, 90.0, 0.0],
                [75.0, 95.0, 5.0],
                [72.0, 92.0, 3.0],
            ],
            thumb: [10.0, -5.0, 5.0, 15.0, 25.0],
        },
    }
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
            trials_per_type: 30,
            closing_frames: 20,
            hold_frames: 10,
            opening_frames: 20,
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

/// One trial's open and closed angles.
fn trial(t: GraspType, rng: &mut impl Rng) -> (Angles, Angles) {
    let c = closed(t);
    let aperture = rng.random_range(0.8..1.1f32);
    let mut open = [[0f32; 3]; JOINT_COUNT];
    let mut shut = [[0f32; 3]; JOINT_COUNT];
    let spread = rng.random_range(0.0..10.0f32);
    for f in 0..4 {
        let [mcp, pip, abd] = c.fingers[f];
        let jitter = |rng: &mut _, s: f32| s * normal(rng);
        let pip_c = (pip * aperture + jitter(rng, 5.0)).max(0.0);
        shut[3 * f] = [
            mcp * aperture + jitter(rng, 5.0),
            abd + jitter(rng, 3.0),
            jitter(rng, 2.0),
        ];
        shut[3 * f + 1] = [pip_c, jitter(rng, 1.5), jitter(rng, 1.5)];
        shut[3 * f + 2] = [pip_c * 2.0 / 3.0 + jitter(rng, 3.0), jitter(rng, 1.5), jitter(rng, 1.5)];
        // The open hand before the grasp: slightly flexed, fingers spread a little.
        let spread_dir = [1.0, 0.2, -1.6, -0.8][f];
        let pip_o = rng.random_range(5.0..15.0f32);
        open[3 * f] = [rng.random_range(0.0..12.0), spread * spread_dir + jitter(rng, 2.0), 0.0];
        open[3 * f + 1] = [pip_o, 0.0, 0.0];
        open[3 * f + 2] = [pip_o * 2.0 / 3.0, 0.0, 0.0];
    }
    let [cmc_f, cmc_a, cmc_t, mcp, ip] = c.thumb;
    let j = |rng: &mut _, s: f32| s * normal(rng);
    shut[12] = [cmc_f * aperture + j(rng, 5.0), cmc_a + j(rng, 5.0), cmc_t + j(rng, 4.0)];
    shut[13] = [mcp * aperture + j(rng, 4.0), j(rng, 2.0), j(rng, 2.0)];
    // The IP follows the MCP.
    shut[14] = [
        ip * aperture + 0.3 * (shut[13][0] - mcp * aperture) + j(rng, 4.0),
        j(rng, 1.5),
        j(rng, 1.5),
    ];
    open[12] = [rng.random_range(-10.0..5.0), rng.random_range(10.0..30.0), 0.0];
    open[13] = [rng.random_range(0.0..10.0), 0.0, 0.0];
    open[14] = [rng.random_range(0.0..10.0), 0.0, 0.0];
    (open, shut)
}

/// Generates the demonstrations: every type's trials in [`GraspType::ALL`] order,
/// each trial one sequence, labelled with its type.
pub fn generate(hand: &Hand, config: &SyntheticConfig, seed: u64) -> Demonstrations {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut out = Demonstrations::default();
    let mut seq = 0u32;
    for t in GraspType::ALL {
        for _ in 0..config.trials_per_type {
            let (open, shut) = trial(t, &mut rng);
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
                // The DIP coupling holds frame by frame, not only at the end.
                for f in 0..4 {
                    a[3 * f + 2][0] = a[3 * f + 1][0] * 2.0 / 3.0 + 0.7 * normal(&mut rng);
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
    out
}
