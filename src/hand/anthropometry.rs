//! The default hand, built from a hand length by published anthropometric ratios, and
//! the builder that turns any set of rest joint positions (the default's, or a glTF
//! hand's) into a [`Hand`] with axes, ranges of motion, sensors and pairs.
//!
//! Segment lengths are Buchholz, Armstrong & Goldstein (1992), "Anthropometric data
//! for describing the kinematics of the human hand", *Ergonomics* 35(3):261-273,
//! Table 3: each segment's length as a fraction of hand length (wrist crease to the
//! middle fingertip). Their "metacarpal" of a finger runs from the wrist to the MCP
//! joint, the thumb's from its CMC joint to its MCP joint; the distal segment ends at
//! the tip. Palm layout, segment thicknesses and the thumb's rest direction are
//! typical adult values scaled by hand length; ranges of motion are typical active
//! ranges from the clinical literature, rounded and slightly widened so that they flag
//! implausible postures rather than unusual ones.

use glam::Vec3;

use super::collision::{Capsule, Collision, Palm};
use super::{Digit, Group, Hand, JOINT_COUNT, JOINT_NAMES, Joint, JointAxes, RangeOfMotion, Sensor, SensorPair, Side};

/// Hand length of the default hand: a typical adult (metres).
pub const DEFAULT_HAND_LENGTH: f32 = 0.19;

/// Buchholz et al. (1992) segment lengths / hand length, per digit in posture order
/// (index, middle, pinky, ring, thumb): metacarpal, proximal, middle, distal. The
/// thumb has no middle phalanx: its entries are metacarpal, proximal, distal.
pub const BUCHHOLZ_1992: [[f32; 4]; 5] = [
    [0.463, 0.245, 0.143, 0.097],
    [0.446, 0.266, 0.170, 0.108],
    [0.414, 0.204, 0.117, 0.093],
    [0.421, 0.244, 0.165, 0.107],
    [0.251, 0.196, 0.158, 0.0],
];

/// Rest geometry of a right hand in the hand frame, everything a [`Hand`] is built
/// from.
#[derive(Clone, Debug)]
pub struct HandGeometry {
    pub joints: [Vec3; JOINT_COUNT],
    /// Digit tips, posture order.
    pub tips: [Vec3; 5],
    /// Diameter of the segment after each joint (metres).
    pub thickness: [f32; JOINT_COUNT],
    /// Half the palm's thickness (metres).
    pub palm_half_thickness: f32,
    /// The palm's mid-plane, as its hand-frame z (metres): 0 where the bones run
    /// through the middle of the palm (the default hand); a skinned hand's palm may be
    /// thicker on its palmar side than on its back.
    pub palm_mid_z: f32,
    /// Each segment's collision capsule radius, where it is not half the segment's
    /// thickness (a skinned hand's capsules enclose its skin, which reaches farther
    /// from the bone than the pad its sensor sits on).
    pub capsule_radius: Option<[f32; JOINT_COUNT]>,
}

impl HandGeometry {
    /// The default geometry for a hand length (metres).
    pub fn anthropometric(length: f32) -> HandGeometry {
        let s = length;
        // MCP rows: lateral position (y) and the palm's transverse arch (z), in hand lengths.
        let mcp_yz = [[0.11, 0.0], [0.0, 0.0], [-0.19, -0.025], [-0.10, -0.01]];
        // Thickness of proximal, middle, distal segments in hand lengths, per finger.
        let finger_thickness = [
            [0.105, 0.092, 0.082],
            [0.108, 0.095, 0.084],
            [0.090, 0.078, 0.070],
            [0.100, 0.088, 0.079],
        ];
        let mut joints = [Vec3::ZERO; JOINT_COUNT];
        let mut tips = [Vec3::ZERO; 5];
        let mut thickness = [0.0; JOINT_COUNT];
        for f in 0..4 {
            let [met, l1, l2, l3] = BUCHHOLZ_1992[f].map(|c| c * s);
            let [y, z] = mcp_yz[f].map(|c| c * s);
            let mcp = Vec3::new((met * met - y * y - z * z).sqrt(), y, z);
            // At rest a finger goes on straight along its metacarpal, in the palm plane.
            let d = Vec3::new(mcp.x, mcp.y, 0.0).normalize();
            joints[3 * f] = mcp;
            joints[3 * f + 1] = mcp + l1 * d;
            joints[3 * f + 2] = mcp + (l1 + l2) * d;
            tips[f] = mcp + (l1 + l2 + l3) * d;
            for k in 0..3 {
                thickness[3 * f + k] = finger_thickness[f][k] * s;
            }
        }
        // The thumb: CMC at the base of the thenar eminence; at rest the thumb lies
        // beside the index finger, its metacarpal 40 degrees and its phalanges 30
        // degrees radial of +x, slightly palmar.
        let [met, l1, l2, _] = BUCHHOLZ_1992[4].map(|c| c * s);
        let cmc = Vec3::new(0.12, 0.11, -0.05) * s;
        let dir = |deg: f32, down: f32| Vec3::new(deg.to_radians().cos(), deg.to_radians().sin(), -down).normalize();
        let (d0, d1) = (dir(40.0, 0.15), dir(30.0, 0.1));
        joints[12] = cmc;
        joints[13] = cmc + met * d0;
        joints[14] = joints[13] + l1 * d1;
        tips[4] = joints[14] + l2 * d1;
        thickness[12] = 0.14 * s;
        thickness[13] = 0.115 * s;
        thickness[14] = 0.105 * s;
        HandGeometry {
            joints,
            tips,
            thickness,
            palm_half_thickness: 0.07 * s,
            palm_mid_z: 0.0,
            capsule_radius: None,
        }
    }

    /// The bone from joint `j` to the next joint or tip.
    fn bone(&self, j: usize) -> Vec3 {
        let next = if j % 3 == 2 {
            self.tips[j / 3]
        } else {
            self.joints[j + 1]
        };
        next - self.joints[j]
    }

    /// The [`Hand`] of this geometry: axes from the bones, ranges of motion, the 18
    /// sensors and the antagonistic pairs.
    pub fn build(&self, id: &str, description: &str, source: &str) -> Hand {
        let joints = (0..JOINT_COUNT)
            .map(|j| Joint {
                name: JOINT_NAMES[j],
                rest: self.joints[j],
                axes: self.axes(j),
                range: range_of_motion(j),
            })
            .collect();

        // One sensor per segment, on the bone's axis, half the segment's thickness in
        // radius: its surface is the skin, so a zero gap means the skin touches.
        let mut sensors = Vec::new();
        let segment_names = [["proximal", "middle", "distal"], ["metacarpal", "proximal", "distal"]];
        for j in 0..JOINT_COUNT {
            let digit = Digit::of_joint(j);
            let thumb = digit == Digit::Thumb;
            let along = if j % 3 == 2 { 0.55 } else { 0.5 };
            sensors.push(Sensor {
                name: format!("{}_{}", digit.name(), segment_names[thumb as usize][j % 3]),
                group: if thumb { Group::Thumb } else { Group::Fingers },
                joint: Some(j),
                rest: self.joints[j] + along * self.bone(j),
                radius: 0.5 * self.thickness[j],
            });
        }
        // Three palm sensors, their palmar poles on the palm's skin.
        let (index, middle, pinky, ring) = (self.joints[0], self.joints[3], self.joints[6], self.joints[9]);
        let r = 0.8 * self.palm_half_thickness;
        let z = self.palm_mid_z - (self.palm_half_thickness - r);
        let palm = [
            ("palm_center", Vec3::new(0.6 * middle.x, 0.25 * index.y, z)),
            (
                "palm_distal",
                Vec3::new(0.82 * 0.5 * (middle.x + ring.x), 0.5 * (middle.y + ring.y), z),
            ),
            ("palm_hypothenar", Vec3::new(0.4 * pinky.x, 0.75 * pinky.y, z)),
        ];
        for (name, rest) in palm {
            sensors.push(Sensor {
                name: name.to_string(),
                group: Group::Palm,
                joint: None,
                rest,
                radius: r,
            });
        }

        let id_of = |name: &str| sensors.iter().position(|s| s.name == name).expect("a built-in sensor");
        let pairs = DEFAULT_PAIRS
            .iter()
            .flat_map(|(role, list)| {
                list.iter().map(|&(a, b)| SensorPair {
                    sensors: [id_of(a), id_of(b)],
                    role: role.to_string(),
                })
            })
            .collect();

        let collision = self.collision(&sensors);
        let length = self.tips[1].length();
        Hand {
            id: id.to_string(),
            side: Side::Right,
            description: description.to_string(),
            source: source.to_string(),
            length,
            joints,
            tips: self.tips,
            sensors,
            pairs,
            collision,
        }
    }

    /// The corners of the palm's quadrilateral (see [`HandGeometry::collision`]), in
    /// its mid-plane.
    pub fn palm_corners(&self) -> [Vec3; 4] {
        let t = self.palm_half_thickness;
        let (index, pinky) = (self.joints[0], self.joints[6]);
        let flat = |x: f32, y: f32| Vec3::new(x, y, self.palm_mid_z);
        [
            flat(0.08 * pinky.x, 0.72 * pinky.y),
            flat(pinky.x - 0.5 * t, pinky.y + 0.3 * t),
            flat(index.x - 0.5 * t, index.y - 0.3 * t),
            flat(0.08 * index.x, 0.67 * index.y),
        ]
    }

    /// The collision geometry of this geometry: a capsule per segment with the
    /// segment's sensor radius (half its thickness) anchored on that sensor, and the
    /// palm as a slab as thick as the palm, swept around a quadrilateral in the hand
    /// frame's mid-palm plane (z = [`HandGeometry::palm_mid_z`]): from the wrist (at 8% of the MCPs' distance, 72% of the
    /// little finger's and 67% of the index finger's lateral offset) to half a palm
    /// radius short of the index and little finger MCP joints, so that its rounded
    /// edges reach them. Every palm sensor projects inside it.
    pub fn collision(&self, sensors: &[Sensor]) -> Collision {
        let t = self.palm_half_thickness;
        let corners = self.palm_corners();
        let anchor_of = |j: usize| {
            sensors
                .iter()
                .position(|s| s.joint == Some(j))
                .expect("one built-in sensor per segment")
        };
        Collision {
            capsules: (0..JOINT_COUNT)
                .map(|j| Capsule {
                    joint: j,
                    radius: self
                        .capsule_radius
                        .map_or(0.5 * self.thickness[j], |r| r[j].max(0.5 * self.thickness[j])),
                    anchor: anchor_of(j),
                })
                .collect(),
            palm: Palm {
                corners,
                radius: t,
                anchor: sensors
                    .iter()
                    .position(|s| s.name == "palm_center")
                    .expect("a built-in palm sensor"),
            },
        }
    }

    /// A joint's anatomical axes: twist along the bone; flexion turns the bone towards
    /// the segment's pad (palmar for the fingers; for the thumb, halfway between
    /// palmar and across the palm towards the fingers); abduction completes the frame.
    pub(super) fn axes(&self, j: usize) -> JointAxes {
        let twist = self.bone(j).normalize();
        let pad = if Digit::of_joint(j) == Digit::Thumb {
            twist.cross(Vec3::Z).normalize() - Vec3::Z
        } else {
            Vec3::NEG_Z
        };
        let pad = (pad - pad.dot(twist) * twist).normalize();
        let flexion = twist.cross(pad);
        JointAxes {
            flexion,
            abduction: twist.cross(flexion),
            twist,
        }
    }
}

/// The antagonistic pairs of the built hands, by grasp role. The paper pairs sensors
/// of different opposition groups; pairing every such sensor (81 pairs) would weigh
/// the palm as much as the fingertips, so each pair is one way a human hand actually
/// squeezes an object between two of its surfaces:
/// - *pad opposition* (precision, tip and tripod grasps): the thumb pad against each
///   fingertip pad;
/// - *side opposition* (lateral, key grasp): the thumb pad against the side of the
///   index finger's middle phalanx;
/// - *thumb wrap* (cylindrical power grasps): the thumb's proximal phalanx against the
///   middle phalanges wrapping the other side;
/// - *thenar opposition* (power grasps): the thumb's metacarpal (the thenar eminence)
///   against the proximal phalanges;
/// - *palm opposition* (hook, cylindrical, spherical): the fingertips and middle
///   phalanges pressing the object into the palm;
/// - *thumb-palm opposition* (spherical, palmar): the thumb against the ulnar palm.
///
/// Every sensor is in at least one pair.
pub const DEFAULT_PAIRS: [(&str, &[(&str, &str)]); 6] = [
    (
        "pad opposition",
        &[
            ("thumb_distal", "index_distal"),
            ("thumb_distal", "middle_distal"),
            ("thumb_distal", "ring_distal"),
            ("thumb_distal", "pinky_distal"),
        ],
    ),
    ("side opposition", &[("thumb_distal", "index_middle")]),
    (
        "thumb wrap",
        &[
            ("thumb_proximal", "index_middle"),
            ("thumb_proximal", "middle_middle"),
            ("thumb_proximal", "ring_middle"),
            ("thumb_proximal", "pinky_middle"),
        ],
    ),
    (
        "thenar opposition",
        &[
            ("thumb_metacarpal", "index_proximal"),
            ("thumb_metacarpal", "middle_proximal"),
            ("thumb_metacarpal", "ring_proximal"),
            ("thumb_metacarpal", "pinky_proximal"),
        ],
    ),
    (
        "palm opposition",
        &[
            ("palm_center", "index_distal"),
            ("palm_center", "middle_distal"),
            ("palm_hypothenar", "ring_distal"),
            ("palm_hypothenar", "pinky_distal"),
            ("palm_distal", "index_middle"),
            ("palm_distal", "middle_middle"),
            ("palm_distal", "ring_middle"),
            ("palm_distal", "pinky_middle"),
        ],
    ),
    (
        "thumb-palm opposition",
        &[("thumb_distal", "palm_hypothenar"), ("thumb_proximal", "palm_distal")],
    ),
];

/// How far a finger's DIP flexes per radian of its PIP's flexion in a grasp: the
/// distal joint cannot flex on its own (the oblique retinacular ligament couples it to
/// the middle one; Rijpkema & Girard 1991 measured about 2/3). It bounds how far
/// closing flexes a DIP; captured grasps (DexYCB's MANO fits) hold it nearer 0.35 of
/// the PIP, which the default model's demonstrations follow
/// (`space::synthetic::Calibration::dip_per_pip`).
pub const DIP_PER_PIP: f32 = 0.6;

/// Ranges of motion (degrees) by joint: finger MCP, PIP and DIP, thumb CMC, MCP and IP.
fn range_of_motion(j: usize) -> RangeOfMotion {
    let thumb = Digit::of_joint(j) == Digit::Thumb;
    let pinky = Digit::of_joint(j) == Digit::Pinky;
    match (thumb, j % 3) {
        (false, 0) => RangeOfMotion {
            flexion: [-30.0, 95.0],
            abduction: if pinky { [-35.0, 30.0] } else { [-25.0, 25.0] },
            twist: [-20.0, 20.0],
        },
        (false, 1) => RangeOfMotion {
            flexion: [-10.0, 115.0],
            abduction: [-12.0, 12.0],
            twist: [-15.0, 15.0],
        },
        (false, _) => RangeOfMotion {
            flexion: [-25.0, 90.0],
            abduction: [-12.0, 12.0],
            twist: [-15.0, 15.0],
        },
        (true, 0) => RangeOfMotion {
            flexion: [-25.0, 60.0],
            abduction: [-40.0, 60.0],
            twist: [-40.0, 50.0],
        },
        // The thumb's MCP and IP sit turned in captured hands (DexYCB's MANO fits:
        // MCP twist 23 and IP abduction 18, twist -19 degrees on average), beyond the
        // clinical table's ranges: these are widened to hold them.
        (true, 1) => RangeOfMotion {
            flexion: [-15.0, 70.0],
            abduction: [-20.0, 20.0],
            twist: [-20.0, 30.0],
        },
        (true, _) => RangeOfMotion {
            flexion: [-25.0, 90.0],
            abduction: [-12.0, 25.0],
            twist: [-25.0, 15.0],
        },
    }
}

impl Hand {
    /// The default right hand, as shipped in `assets/hands/default-right.json`.
    pub fn default_right() -> Hand {
        Hand::anthropometric(DEFAULT_HAND_LENGTH)
    }

    /// A right hand of the given length (wrist crease to middle fingertip, metres).
    pub fn anthropometric(length: f32) -> Hand {
        let id = if length == DEFAULT_HAND_LENGTH {
            "default-right".to_string()
        } else {
            format!("anthropometric-{:.0}mm-right", length * 1000.0)
        };
        HandGeometry::anthropometric(length).build(
            &id,
            &format!(
                "A right hand of length {:.0} mm built from anthropometric ratios",
                length * 1000.0
            ),
            "Buchholz, Armstrong & Goldstein (1992), Ergonomics 35(3):261-273 (segment lengths); \
             typical adult palm layout, thicknesses and ranges of motion scaled by hand length",
        )
    }
}
