//! The grasp metric M of the paper (eq. 5-6) from sensor readings, every component
//! visible: readings in, [`Metric`] out. Taking the readings (kinematics, closest
//! points, signs) is the evaluator's job ([`crate::eval`]); the GPU's score kernel is
//! held against [`score`].
//!
//! # Units
//! The paper adds distances and angles without saying in which units. Here distances
//! are in **centimetres** and angles in **radians** ([`MetricConfig::distance_unit_m`]):
//! at the scale of a hand, a 1 cm gap and a 1 rad (57 degree) miss of the friction
//! cone are about equally bad, so neither term swamps the other. In metres the
//! distances would be a hundredth of the angles and the fingers would not close; in
//! millimetres the angles would not matter. The penalty V = 100 per penetrating sensor
//! then outweighs a metre of gap, as the paper intends.
//!
//! # Terms, per antagonistic pair (i, j)
//! - `d` = the gap between the sensor's sphere and the surface: `max(0, s - r)` for a
//!   centre at signed distance `s` and radius `r`, so 0 when the sphere touches;
//! - `a` = the angle at each end between the line joining the two contact points (the
//!   closest surface points) and the inward contact normal (the direction a finger
//!   pushes); a line shorter than 1 um counts as a right angle at both ends;
//! - `v` = V when the sensor penetrates: its centre is inside the object (signed
//!   distance below 0). The sphere itself may overlap the surface by up to its radius:
//!   that is the soft pad pressing on the object, counted as contact, not penetration.
//!
//! M = sum over pairs of `d_i + a_i + v_i + d_j + a_j + v_j`, plus two hooks: the
//! grasp-space feasibility penalty (when the posture's GMM log-density is below
//! log tau) and a joint-limit penalty proportional to how far a posture leaves the
//! hand's ranges of motion.

use glam::Vec3;
use serde::Serialize;

use crate::hand::Group;

/// The metric's weights and tolerances.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MetricConfig {
    /// V of eq. 5: added per pair member whose sensor penetrates.
    pub penetration_penalty: f32,
    /// Metres per distance unit of M (0.01: centimetres).
    pub distance_unit_m: f32,
    /// A sensor whose gap is at most this (metres) is in contact.
    pub contact_tolerance_m: f32,
    /// Coefficient of friction mu: the cone's half-angle is atan(mu).
    pub friction: f32,
    /// Added when the posture's log-density is below log tau.
    pub infeasible_penalty: f32,
    /// Added per radian a posture leaves the ranges of motion.
    pub joint_limit_weight: f32,
    /// A sensor counts as penetrating when its centre is less than this far outside
    /// (metres; 0: only when inside). Searching on a simplified proxy, the proxy's
    /// deviation from the object keeps the search on the safe side.
    pub penetration_margin_m: f32,
}

impl Default for MetricConfig {
    fn default() -> Self {
        MetricConfig {
            penetration_penalty: 100.0,
            distance_unit_m: 0.01,
            contact_tolerance_m: 0.002,
            friction: 0.5,
            infeasible_penalty: 1000.0,
            joint_limit_weight: 10.0,
            penetration_margin_m: 0.0,
        }
    }
}

impl MetricConfig {
    /// The friction cone's half-angle, radians.
    pub fn cone_angle(&self) -> f32 {
        self.friction.atan()
    }

    /// Checks that every weight is finite and non-negative, the tolerances positive.
    pub fn validate(&self) -> Result<(), String> {
        let fields = [
            ("penetration penalty", self.penetration_penalty),
            ("distance unit", self.distance_unit_m),
            ("contact tolerance", self.contact_tolerance_m),
            ("friction coefficient", self.friction),
            ("infeasible penalty", self.infeasible_penalty),
            ("joint-limit weight", self.joint_limit_weight),
            ("penetration margin", self.penetration_margin_m),
        ];
        for (name, v) in fields {
            if !v.is_finite() || v < 0.0 {
                return Err(format!("the {name} must be a finite number >= 0, not {v}"));
            }
        }
        if self.distance_unit_m == 0.0 {
            return Err("the distance unit must be positive".into());
        }
        Ok(())
    }
}

/// What one sensor sees.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SensorReading {
    /// Object frame, metres.
    pub center: Vec3,
    pub radius: f32,
    /// From the centre to the surface, negative inside.
    pub signed_distance: f32,
    pub closest_point: Vec3,
    /// The outward normal of the closest feature.
    pub normal: Vec3,
    /// `max(0, signed_distance - radius)`, metres.
    pub gap: f32,
    pub penetrating: bool,
}

/// Below this length (metres) the line between two contact points has no direction.
pub const MIN_CONTACT_LINE: f32 = 1e-6;

/// The angles (radians) between the line joining two contact points and each inward
/// contact normal.
#[inline]
pub fn pair_angles(a: &SensorReading, b: &SensorReading) -> [f32; 2] {
    let line = b.closest_point - a.closest_point;
    let len = line.length();
    if len < MIN_CONTACT_LINE {
        return [std::f32::consts::FRAC_PI_2; 2];
    }
    let u = line / len;
    [angle_between(u, -a.normal), angle_between(-u, -b.normal)]
}

/// The angle between two vectors, radians, as atan2(|u x n|, u . n): well conditioned
/// near 0 and pi, where acos of the dot product is not.
#[inline]
pub fn angle_between(u: Vec3, n: Vec3) -> f32 {
    u.cross(n).length().atan2(u.dot(n))
}

/// Penalties that do not come from the sensors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PostureTerms {
    /// Radians outside the ranges of motion, summed ([`Hand::range_excess`]).
    pub range_excess: f32,
    pub joints_out_of_range: u32,
    /// The posture's GMM log-density and the model's log tau, when a grasp-space
    /// model is in use.
    pub density: Option<(f32, f32)>,
}

/// Every component of M for one grasp.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Metric {
    /// The sum of every term below that is a cost.
    pub total: f32,
    /// Sum of the pairs' gaps, in distance units (cm).
    pub distance: f32,
    /// Sum of the pairs' cone angles, radians.
    pub angle: f32,
    /// The V sum over pair members.
    pub penetration: f32,
    /// Sensors whose centre is inside the object.
    pub penetrating: u32,
    /// How deep the deepest penetrating centre is, metres (0 if none).
    pub max_penetration_m: f32,
    /// Sensors whose gap is within the contact tolerance.
    pub contacts: u32,
    /// Opposition groups with at least one contact.
    pub contact_groups: u32,
    /// Pairs whose both angles are inside the friction cone.
    pub pairs_in_cone: u32,
    /// Pairs in the cone with both sensors in contact and neither penetrating.
    pub stable_pairs: u32,
    /// The joint-limit penalty.
    pub joint_limit: f32,
    pub joints_out_of_range: u32,
    /// The feasibility penalty (0, or the infeasible penalty when below tau).
    pub feasibility: f32,
    /// The posture's GMM log-density, when a model is in use.
    pub log_density: Option<f32>,
}

impl Metric {
    /// A grasp that holds: no penetrating sensor, contacts from at least two
    /// opposition groups, and (with a grasp space) a natural posture.
    pub fn is_sound(&self) -> bool {
        self.penetrating == 0 && self.contact_groups >= 2 && self.feasibility == 0.0
    }
}

/// M from the sensor readings: the part of the metric the GPU's score shader twins.
/// `groups[i]` is sensor `i`'s opposition group.
pub fn score(
    readings: &[SensorReading],
    groups: &[Group],
    pairs: &[[usize; 2]],
    config: &MetricConfig,
    terms: &PostureTerms,
) -> Metric {
    let mut m = Metric::default();
    let cone = config.cone_angle();
    let pen = |r: &SensorReading| r.penetrating || r.signed_distance < config.penetration_margin_m;
    for &[i, j] in pairs {
        let (a, b) = (&readings[i], &readings[j]);
        let [ai, aj] = pair_angles(a, b);
        m.distance += (a.gap + b.gap) / config.distance_unit_m;
        m.angle += ai + aj;
        m.penetration += config.penetration_penalty * (pen(a) as u32 + pen(b) as u32) as f32;
        if ai < cone && aj < cone {
            m.pairs_in_cone += 1;
            let touching = |r: &SensorReading| r.gap <= config.contact_tolerance_m && !pen(r);
            if touching(a) && touching(b) {
                m.stable_pairs += 1;
            }
        }
    }
    let mut groups_touching = [false; 3];
    for (r, g) in readings.iter().zip(groups) {
        if pen(r) {
            m.penetrating += 1;
            m.max_penetration_m = m.max_penetration_m.max(-r.signed_distance);
        }
        if r.gap <= config.contact_tolerance_m {
            m.contacts += 1;
            groups_touching[g.index()] = true;
        }
    }
    m.contact_groups = groups_touching.iter().filter(|&&t| t).count() as u32;
    m.joint_limit = config.joint_limit_weight * terms.range_excess;
    m.joints_out_of_range = terms.joints_out_of_range;
    if let Some((log_density, log_tau)) = terms.density {
        m.log_density = Some(log_density);
        if !(log_density >= log_tau) {
            m.feasibility = config.infeasible_penalty;
        }
    }
    m.total = m.distance + m.angle + m.penetration + m.joint_limit + m.feasibility;
    m
}

/// One grasp evaluated: every sensor's reading and the metric.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    pub sensors: Vec<SensorReading>,
    /// Each pair's two angles, radians, in the hand's pair order.
    pub angles: Vec<[f32; 2]>,
    pub metric: Metric,
}
