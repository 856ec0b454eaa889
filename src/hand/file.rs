//! Hand files: versioned JSON, as `assets/hands/default-right.json`. Loading checks
//! everything a hand must satisfy and names what is wrong.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::collision::{Capsule, Collision, Palm};
use super::error::HandError;
use super::{Group, Hand, JOINT_COUNT, JOINT_NAMES, Joint, JointAxes, RangeOfMotion, Sensor, SensorPair, Side};

/// The `format` field of a hand file.
pub const HAND_FORMAT: &str = "graspforge-hand";
/// The hand file version this program writes. Version 1 files (before collision
/// geometry) are read too: their capsules and palm are derived from their sensors.
pub const HAND_VERSION: u32 = 2;

/// The default right hand, embedded (its file is `assets/hands/default-right.json`).
pub const DEFAULT_HAND_JSON: &str = include_str!("../../assets/hands/default-right.json");

const FRAME: &str = "metres; origin at the wrist joint centre; +x from the wrist towards the middle finger's \
    MCP joint; +y towards the thumb on a right hand (a left hand is the mirror image, thumb on -y); \
    +z out of the back of the hand (the palm faces -z)";

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct HandFile {
    format: String,
    version: u32,
    id: String,
    side: Side,
    description: String,
    source: String,
    frame: String,
    /// Wrist joint centre to the middle fingertip, metres.
    length_m: f32,
    joints: Vec<JointEntry>,
    tips: Vec<TipEntry>,
    sensors: Vec<SensorEntry>,
    pairs: Vec<PairEntry>,
    /// Version 2 on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    collision: Option<CollisionEntry>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CollisionEntry {
    capsules: Vec<CapsuleEntry>,
    palm: PalmEntry,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CapsuleEntry {
    /// The segment from this joint to the next joint of its digit, or its tip.
    joint: String,
    radius_m: f32,
    /// The sensor on its axis.
    anchor: String,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PalmEntry {
    /// A planar convex quadrilateral, hand frame, corners in order.
    corners: [Vec3; 4],
    /// Half the palm's thickness: the slab is the quadrilateral swept by a sphere of it.
    radius_m: f32,
    /// A palm sensor near the quadrilateral.
    anchor: String,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointEntry {
    name: String,
    parent: Option<String>,
    rest: Vec3,
    axes: JointAxes,
    range_deg: RangeOfMotion,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TipEntry {
    digit: super::Digit,
    rest: Vec3,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorEntry {
    name: String,
    group: Group,
    /// The joint whose segment carries the sensor; `null`: the palm.
    joint: Option<String>,
    rest: Vec3,
    radius_m: f32,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PairEntry {
    sensors: [String; 2],
    role: String,
}

impl Hand {
    /// The hand as a hand file (pretty JSON).
    pub fn to_json(&self) -> String {
        let name = |j: Option<usize>| j.map(|j| JOINT_NAMES[j].to_string());
        let file = HandFile {
            format: HAND_FORMAT.to_string(),
            version: HAND_VERSION,
            id: self.id.clone(),
            side: self.side,
            description: self.description.clone(),
            source: self.source.clone(),
            frame: FRAME.to_string(),
            length_m: self.length,
            joints: self
                .joints
                .iter()
                .enumerate()
                .map(|(j, joint)| JointEntry {
                    name: joint.name.to_string(),
                    parent: name(super::parent(j)),
                    rest: joint.rest,
                    axes: joint.axes,
                    range_deg: joint.range,
                })
                .collect(),
            tips: super::Digit::ALL
                .iter()
                .zip(self.tips)
                .map(|(&digit, rest)| TipEntry { digit, rest })
                .collect(),
            sensors: self
                .sensors
                .iter()
                .map(|s| SensorEntry {
                    name: s.name.clone(),
                    group: s.group,
                    joint: name(s.joint),
                    rest: s.rest,
                    radius_m: s.radius,
                })
                .collect(),
            pairs: self
                .pairs
                .iter()
                .map(|p| PairEntry {
                    sensors: p.sensors.map(|i| self.sensors[i].name.clone()),
                    role: p.role.clone(),
                })
                .collect(),
            collision: Some(CollisionEntry {
                capsules: self
                    .collision
                    .capsules
                    .iter()
                    .map(|c| CapsuleEntry {
                        joint: JOINT_NAMES[c.joint].to_string(),
                        radius_m: c.radius,
                        anchor: self.sensors[c.anchor].name.clone(),
                    })
                    .collect(),
                palm: PalmEntry {
                    corners: self.collision.palm.corners,
                    radius_m: self.collision.palm.radius,
                    anchor: self.sensors[self.collision.palm.anchor].name.clone(),
                },
            }),
        };
        let mut s = serde_json::to_string_pretty(&file).expect("a hand serializes");
        s.push('\n');
        s
    }

    /// Parses and checks a hand file's text; `path` names it in errors.
    pub fn from_json(text: &str, path: &Path) -> Result<Hand, HandError> {
        let invalid = |message: String| HandError::Invalid {
            path: path.to_path_buf(),
            message,
        };
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| invalid(format!("not JSON: {e}")))?;
        match value.get("format").and_then(|f| f.as_str()) {
            Some(HAND_FORMAT) => {}
            other => return Err(invalid(format!("format is {other:?}, expected \"{HAND_FORMAT}\""))),
        }
        match value.get("version").and_then(|v| v.as_u64()) {
            Some(v) if v == HAND_VERSION as u64 || v == 1 => {}
            other => {
                return Err(invalid(format!(
                    "version {other:?}: this program reads hand files of versions 1 to {HAND_VERSION}"
                )));
            }
        }
        let file: HandFile = serde_json::from_value(value).map_err(|e| invalid(e.to_string()))?;
        if file.version >= 2 && file.collision.is_none() {
            return Err(invalid("a version 2 hand file needs its collision geometry".into()));
        }
        file.into_hand().map_err(invalid)
    }

    /// Reads a hand: a hand file (.json) or a glTF hand (.glb, .gltf, see
    /// [`super::gltf_hand`]).
    pub fn load(path: &Path) -> Result<Hand, HandError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .unwrap_or("")
            .to_ascii_lowercase();
        if ext == "glb" || ext == "gltf" {
            return super::gltf_hand::GltfHand::load(path, None).map(|g| g.hand);
        }
        let text = std::fs::read_to_string(path).map_err(|source| HandError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Hand::from_json(&text, path)
    }

    /// A hand by id or path: `default-right` (also `default`), `default-left`, or a
    /// file, relative paths taken from `base` when given.
    pub fn resolve(spec: &str, base: Option<&Path>) -> Result<Hand, HandError> {
        match spec {
            "default" | "default-right" => return Ok(Hand::embedded_default()),
            "default-left" => return Ok(Hand::embedded_default().mirrored()),
            _ => {}
        }
        match candidates(Path::new(spec), base).first() {
            Some(p) => Hand::load(p),
            None => Err(HandError::Unknown(spec.to_string())),
        }
    }

    /// The shipped default right hand.
    pub fn embedded_default() -> Hand {
        Hand::from_json(DEFAULT_HAND_JSON, Path::new("assets/hands/default-right.json"))
            .expect("the embedded default hand is valid (tests/hand.rs)")
    }
}

fn finite(what: &str, values: &[f32]) -> Result<(), String> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(v) => Err(format!("{what} has a non-finite number ({v})")),
        None => Ok(()),
    }
}

impl HandFile {
    fn into_hand(self) -> Result<Hand, String> {
        if self.joints.len() != JOINT_COUNT {
            return Err(format!("{} joints, expected {JOINT_COUNT}", self.joints.len()));
        }
        let joints: Vec<Joint> = self
            .joints
            .into_iter()
            .enumerate()
            .map(|(j, e)| e.into_joint(j))
            .collect::<Result<_, _>>()?;
        let tips = tips_of(&self.tips)?;
        let sensors = sensors_of(self.sensors)?;
        let pairs = pairs_of(self.pairs, &sensors)?;
        let collision = match self.collision {
            Some(c) => collision_of(c, &sensors)?,
            None => derived_collision(&joints, &tips, &sensors)?,
        };
        let rest_pose = |j: usize| {
            let b = if j % 3 == 2 { tips[j / 3] } else { joints[j + 1].rest };
            [joints[j].rest, b]
        };
        collision.check(
            |i| sensors.get(i).map(|s| (s.name.as_str(), s.joint, s.rest)),
            rest_pose,
        )?;
        if !(self.length_m.is_finite() && self.length_m > 0.0) {
            return Err(format!("length_m is {}", self.length_m));
        }
        if self.length_m > 0.5 || self.length_m < 0.05 {
            return Err(format!(
                "length_m is {} m: a hand is 0.05 to 0.5 m long (hand files are in metres)",
                self.length_m
            ));
        }
        Ok(Hand {
            id: self.id,
            side: self.side,
            description: self.description,
            source: self.source,
            length: self.length_m,
            joints,
            tips,
            sensors,
            pairs,
            collision,
        })
    }
}

impl JointEntry {
    /// Joint `j`, checked: its name and parent in MANO order, finite unit orthogonal
    /// axes, ranges that are ranges.
    fn into_joint(self, j: usize) -> Result<Joint, String> {
        let e = self;
        if e.name != JOINT_NAMES[j] {
            return Err(format!(
                "joint {j} is \"{}\", expected \"{}\" (joints are in MANO order: {})",
                e.name,
                JOINT_NAMES[j],
                JOINT_NAMES.join(", ")
            ));
        }
        let parent = super::parent(j).map(|p| JOINT_NAMES[p].to_string());
        if e.parent != parent {
            return Err(format!(
                "joint {} has parent {:?}, expected {:?}",
                e.name, e.parent, parent
            ));
        }
        let a = &e.axes;
        finite(
            &e.name,
            &[
                a.flexion.to_array(),
                a.abduction.to_array(),
                a.twist.to_array(),
                e.rest.to_array(),
            ]
            .concat(),
        )?;
        for (axis, v) in [("flexion", a.flexion), ("abduction", a.abduction), ("twist", a.twist)] {
            if (v.length() - 1.0).abs() > 1e-3 {
                return Err(format!("joint {}: {axis} axis is not a unit vector", e.name));
            }
        }
        if a.flexion.dot(a.abduction).abs() > 1e-3
            || a.flexion.dot(a.twist).abs() > 1e-3
            || a.abduction.dot(a.twist).abs() > 1e-3
        {
            return Err(format!("joint {}: axes are not orthogonal", e.name));
        }
        let g = &e.range_deg;
        for (axis, [lo, hi]) in [("flexion", g.flexion), ("abduction", g.abduction), ("twist", g.twist)] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(format!("joint {}: {axis} range [{lo}, {hi}] is not a range", e.name));
            }
        }
        Ok(Joint {
            name: JOINT_NAMES[j],
            rest: e.rest,
            axes: e.axes,
            range: e.range_deg,
        })
    }
}

/// The five tips, checked: in digit order, finite.
fn tips_of(entries: &[TipEntry]) -> Result<[Vec3; 5], String> {
    if entries.len() != 5 {
        return Err(format!("{} tips, expected 5", entries.len()));
    }
    let mut tips = [Vec3::ZERO; 5];
    for (d, t) in entries.iter().enumerate() {
        if t.digit != super::Digit::ALL[d] {
            return Err(format!(
                "tip {d} is for {:?}, expected {:?}",
                t.digit,
                super::Digit::ALL[d]
            ));
        }
        finite("a tip", &t.rest.to_array())?;
        tips[d] = t.rest;
    }
    Ok(tips)
}

/// The sensors, checked: at least one, named once each, on known joints, finite,
/// with positive radii.
fn sensors_of(entries: Vec<SensorEntry>) -> Result<Vec<Sensor>, String> {
    if entries.is_empty() {
        return Err("no sensors".into());
    }
    let mut names = HashSet::new();
    let mut sensors = Vec::with_capacity(entries.len());
    for s in entries {
        if !names.insert(s.name.clone()) {
            return Err(format!("two sensors are named \"{}\"", s.name));
        }
        let joint = match &s.joint {
            None => None,
            Some(n) => Some(
                JOINT_NAMES
                    .iter()
                    .position(|j| j == n)
                    .ok_or_else(|| format!("sensor {} is on unknown joint \"{n}\"", s.name))?,
            ),
        };
        finite(
            &format!("sensor {}", s.name),
            &[s.rest.x, s.rest.y, s.rest.z, s.radius_m],
        )?;
        if s.radius_m <= 0.0 {
            return Err(format!(
                "sensor {} has radius {} m; radii are positive",
                s.name, s.radius_m
            ));
        }
        sensors.push(Sensor {
            name: s.name,
            group: s.group,
            joint,
            rest: s.rest,
            radius: s.radius_m,
        });
    }
    Ok(sensors)
}

/// The antagonistic pairs, checked: at least one, of known sensors in different
/// groups.
fn pairs_of(entries: Vec<PairEntry>, sensors: &[Sensor]) -> Result<Vec<SensorPair>, String> {
    let mut pairs = Vec::with_capacity(entries.len());
    for p in entries {
        let ids: Vec<usize> =
            p.sensors
                .iter()
                .map(|n| {
                    sensors.iter().position(|s| &s.name == n).ok_or_else(|| {
                        format!("pair ({}, {}) names unknown sensor \"{n}\"", p.sensors[0], p.sensors[1])
                    })
                })
                .collect::<Result<_, _>>()?;
        if sensors[ids[0]].group == sensors[ids[1]].group {
            return Err(format!(
                "pair ({}, {}): both sensors are in group {:?}; antagonistic pairs join different groups",
                p.sensors[0], p.sensors[1], sensors[ids[0]].group
            ));
        }
        pairs.push(SensorPair {
            sensors: [ids[0], ids[1]],
            role: p.role,
        });
    }
    if pairs.is_empty() {
        return Err("no antagonistic pairs".into());
    }
    Ok(pairs)
}

/// A version 2 file's collision geometry, its sensors and joints named.
fn collision_of(c: CollisionEntry, sensors: &[Sensor]) -> Result<Collision, String> {
    let sensor = |n: &str| {
        sensors
            .iter()
            .position(|s| s.name == n)
            .ok_or_else(|| format!("collision geometry names unknown sensor \"{n}\""))
    };
    let joint = |n: &str| {
        JOINT_NAMES
            .iter()
            .position(|j| *j == n)
            .ok_or_else(|| format!("collision capsule on unknown joint \"{n}\""))
    };
    Ok(Collision {
        capsules: c
            .capsules
            .iter()
            .map(|e| {
                Ok(Capsule {
                    joint: joint(&e.joint)?,
                    radius: e.radius_m,
                    anchor: sensor(&e.anchor)?,
                })
            })
            .collect::<Result<_, String>>()?,
        palm: Palm {
            corners: c.palm.corners,
            radius: c.palm.radius_m,
            anchor: sensor(&c.palm.anchor)?,
        },
    })
}

/// The collision geometry of a version 1 hand file, which has none: capsules as thick
/// as each segment's sensor, the palm as thick as its centre sensor says (the builder
/// puts its palmar pole on the skin at 80% of the palm's half thickness).
fn derived_collision(joints: &[Joint], tips: &[Vec3; 5], sensors: &[Sensor]) -> Result<Collision, String> {
    let mut geometry = super::anthropometry::HandGeometry::anthropometric(super::anthropometry::DEFAULT_HAND_LENGTH);
    for (j, joint) in joints.iter().enumerate() {
        geometry.joints[j] = joint.rest;
        let s = sensors.iter().find(|s| s.joint == Some(j)).ok_or_else(|| {
            format!(
                "joint {} carries no sensor, so its collision capsule cannot be derived",
                JOINT_NAMES[j]
            )
        })?;
        geometry.thickness[j] = 2.0 * s.radius;
    }
    geometry.tips = *tips;
    let palm = sensors
        .iter()
        .find(|s| s.name == "palm_center")
        .ok_or("no palm_center sensor, so the palm's collision slab cannot be derived")?;
    geometry.palm_half_thickness = palm.radius / 0.8;
    Ok(geometry.collision(sensors))
}

/// Where a file that another file names (a record's hand or object) is looked for: a
/// relative `path` in `base` (the naming file's folder) first, then as written; the
/// files that exist, in that order.
pub fn candidates(path: &Path, base: Option<&Path>) -> Vec<PathBuf> {
    base.filter(|_| path.is_relative())
        .map(|b| b.join(path))
        .into_iter()
        .chain(std::iter::once(path.to_path_buf()))
        .filter(|p| p.is_file())
        .collect()
}
