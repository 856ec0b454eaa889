//! The grasp metric M of the paper (eq. 5-6) from sensor and collision readings, every
//! component visible: readings in, [`Metric`] out. Taking the readings (kinematics,
//! closest points, signs, collision queries) is the evaluator's job
//! ([`crate::eval`]); the GPU's score kernel is held against [`score`].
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
//! # Penetration: "so that no finger unrealistically enters the object"
//! A sphere of radius `r` whose centre is at signed distance `s` reaches `r - s` into
//! the object (its *depth*; no point of the sphere is deeper). A soft pad may press in
//! a little: a part **penetrates** when its depth exceeds the pad-compression
//! allowance ([`MetricConfig::penetration_allowance_m`], 1 mm by default). The same
//! holds for the hand's collision primitives ([`crate::hand::collision`]): a capsule
//! or the palm's slab reaches `r - s` into the object, `s` now the signed distance of
//! its core (segment or quadrilateral), so the test covers the whole surface that is
//! drawn and exported, not just 18 points of it.
//!
//! # Terms
//! Per antagonistic pair (i, j):
//! - `d` = the gap between the sensor's sphere and the surface: `max(0, s - r)`, so 0
//!   when the sphere touches;
//! - `a` = the angle at each end between the line joining the two contact points (the
//!   closest surface points) and the inward contact normal (the direction a finger
//!   pushes); a line shorter than 1 um counts as a right angle at both ends;
//! - `v` = V when the sensor penetrates (the paper's penalty, per pair member).
//!
//! M = sum over pairs of `d_i + a_i + v_i + d_j + a_j + v_j`, plus:
//! - V per collision primitive that penetrates (the hand's own surface);
//! - a depth term, `depth_weight` per distance unit of depth summed over every
//!   penetrating sensor and primitive: a penalty that grows with depth, so that a
//!   search inside the object has a slope to climb out along;
//! - the grasp-space feasibility penalty (when the posture's GMM log-density is below
//!   log tau) and a joint-limit penalty proportional to how far a posture leaves the
//!   hand's ranges of motion.
//!
//! A grasp is **sound** ([`Metric::is_sound`]) when no sensor and no part of the hand
//! penetrates, at least 3 sensors touch (gap within the contact tolerance) from at
//! least 2 opposition groups, and the posture is natural (density above tau).

pub mod epsilon;

use glam::Vec3;
use serde::Serialize;

use crate::hand::Group;

/// The metric's weights and tolerances.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MetricConfig {
    /// V of eq. 5: added per pair member whose sensor penetrates, and per penetrating
    /// collision primitive.
    pub penetration_penalty: f32,
    /// Added per distance unit of depth of every penetrating sensor and primitive.
    pub depth_weight: f32,
    /// How far a part may reach into the object before it penetrates: the soft pad's
    /// compression (metres).
    pub penetration_allowance_m: f32,
    /// Metres per distance unit of M (0.01: centimetres).
    pub distance_unit_m: f32,
    /// A sensor whose gap is at most this (metres) is in contact.
    pub contact_tolerance_m: f32,
    /// Coefficient of friction mu: the cone's half-angle is atan(mu).
    pub friction: f32,
    /// Added when the posture's log-density is below log tau.
    pub infeasible_penalty: f32,
    /// Added besides, per nat the log-density is below log tau (at most
    /// [`MAX_INFEASIBLE_EXCESS`] nats): a slope that leads a search out of unnatural
    /// postures, where a flat penalty leaves it wandering.
    pub feasibility_slope: f32,
    /// Added per radian a posture leaves the ranges of motion.
    pub joint_limit_weight: f32,
    /// Added to every depth before it is compared with the allowance (metres; 0 on
    /// the object itself). Searching on a simplified proxy, the proxy's deviation from
    /// the object keeps the search on the safe side.
    pub penetration_margin_m: f32,
}

impl Default for MetricConfig {
    fn default() -> Self {
        MetricConfig {
            penetration_penalty: 100.0,
            depth_weight: 100.0,
            penetration_allowance_m: 0.001,
            distance_unit_m: 0.01,
            contact_tolerance_m: 0.002,
            friction: 0.5,
            infeasible_penalty: 1000.0,
            feasibility_slope: 10.0,
            joint_limit_weight: 10.0,
            penetration_margin_m: 0.0,
        }
    }
}

/// The most nats below log tau the feasibility slope counts (the score shader's
/// `MAX_INFEASIBLE_EXCESS`).
pub const MAX_INFEASIBLE_EXCESS: f32 = 100.0;

/// The largest allowance: a part may not sink more than this before it counts (the
/// collision queries' bounds stay larger than the anchors' offsets).
pub const MAX_ALLOWANCE_M: f32 = 0.005;

impl MetricConfig {
    /// The friction cone's half-angle, radians.
    pub fn cone_angle(&self) -> f32 {
        self.friction.atan()
    }

    /// The feasibility penalty of a posture's log-density: 0 at or above log tau, else
    /// the infeasible penalty and the slope times the shortfall (capped at
    /// [`MAX_INFEASIBLE_EXCESS`] nats; a NaN density counts as the cap).
    #[inline]
    pub fn feasibility(&self, log_density: f32, log_tau: f32) -> f32 {
        if log_density >= log_tau {
            return 0.0;
        }
        let excess = log_tau - log_density;
        let excess = if excess <= MAX_INFEASIBLE_EXCESS {
            excess
        } else {
            MAX_INFEASIBLE_EXCESS
        };
        self.infeasible_penalty + self.feasibility_slope * excess
    }

    /// Whether a part that reaches `depth` metres into the object penetrates.
    #[inline]
    pub fn penetrates(&self, depth: f32) -> bool {
        depth + self.penetration_margin_m > self.penetration_allowance_m
    }

    /// How close (metres) the mesh must come to a primitive's core for the collision
    /// query to report it: closer than the radius (plus the margin), where the
    /// primitive's surface overlaps the object and its depth is positive.
    #[inline]
    pub fn collision_bound(&self, radius: f32) -> f32 {
        radius + self.penetration_margin_m
    }

    /// Checks that every weight is finite and non-negative, the tolerances positive.
    pub fn validate(&self) -> Result<(), String> {
        let fields = [
            ("penetration penalty", self.penetration_penalty),
            ("depth weight", self.depth_weight),
            ("penetration allowance", self.penetration_allowance_m),
            ("distance unit", self.distance_unit_m),
            ("contact tolerance", self.contact_tolerance_m),
            ("friction coefficient", self.friction),
            ("infeasible penalty", self.infeasible_penalty),
            ("feasibility slope", self.feasibility_slope),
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
        if self.penetration_allowance_m > MAX_ALLOWANCE_M {
            return Err(format!(
                "the penetration allowance is {} mm; at most {} mm of a pad may sink into the object",
                self.penetration_allowance_m * 1e3,
                MAX_ALLOWANCE_M * 1e3
            ));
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
    /// How far the sphere reaches into the object: `max(0, radius - signed_distance)`.
    pub depth: f32,
    /// Deeper than the allowance.
    pub penetrating: bool,
}

impl SensorReading {
    pub fn new(
        center: Vec3,
        radius: f32,
        signed_distance: f32,
        closest_point: Vec3,
        normal: Vec3,
        config: &MetricConfig,
    ) -> SensorReading {
        SensorReading {
            center,
            radius,
            signed_distance,
            closest_point,
            normal,
            gap: (signed_distance - radius).max(0.0),
            depth: (radius - signed_distance).max(0.0),
            penetrating: config.penetrates(radius - signed_distance),
        }
    }
}

/// What one collision primitive of the hand (a segment's capsule, the palm's slab)
/// sees.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CollisionReading {
    pub radius: f32,
    /// Whether the mesh came within the query's bound of the core.
    pub found: bool,
    /// The core's signed distance: how close the mesh comes to it, negative when the
    /// core is inside the object. When the mesh is not within the bound, plus or minus
    /// the bound (the side from the anchor sensor).
    pub signed_distance: f32,
    /// Where the mesh comes closest, on the core and on the mesh (found only).
    pub on_core: Vec3,
    pub on_mesh: Vec3,
    /// `max(0, radius - signed_distance)`: how deep the primitive reaches.
    pub depth: f32,
    /// `max(0, signed_distance - radius)`, its surface's gap to the object, when the
    /// query found the mesh within its bound; `None` when it did not: the surface is
    /// then farther than the bound allows to say, and no gap is made up (a primitive
    /// that finds nothing is not touching).
    pub gap: Option<f32>,
    pub penetrating: bool,
}

impl CollisionReading {
    pub fn new(
        radius: f32,
        found: bool,
        signed_distance: f32,
        on_core: Vec3,
        on_mesh: Vec3,
        config: &MetricConfig,
    ) -> CollisionReading {
        CollisionReading {
            radius,
            found,
            signed_distance,
            on_core,
            on_mesh,
            depth: (radius - signed_distance).max(0.0),
            gap: found.then(|| (signed_distance - radius).max(0.0)),
            penetrating: config.penetrates(radius - signed_distance),
        }
    }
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

impl PostureTerms {
    /// M's joint-limit term.
    pub fn joint_limit(&self, config: &MetricConfig) -> f32 {
        config.joint_limit_weight * self.range_excess
    }

    /// M's feasibility term (0 without a model).
    pub fn feasibility(&self, config: &MetricConfig) -> f32 {
        self.density.map_or(0.0, |(d, tau)| config.feasibility(d, tau))
    }
}

/// What one sensor's reading alone adds to M, a sensor in `pairs` antagonistic pairs:
/// its gap (once per pair), and when it penetrates the penalty V (once per pair) and
/// its depth. The pairs' angles come on top (they need both sensors), and so do the
/// collision terms: the sum over sensors read so far, with the posture terms, is a
/// lower bound of M.
pub fn sensor_cost(r: &SensorReading, pairs: u32, config: &MetricConfig) -> f32 {
    let w = pairs as f32;
    let mut cost = w * r.gap / config.distance_unit_m;
    if r.penetrating {
        cost += w * config.penetration_penalty + config.depth_weight * r.depth / config.distance_unit_m;
    }
    cost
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
    /// V per penetrating pair member and per penetrating collision primitive.
    pub penetration: f32,
    /// The depth term: `depth_weight` per distance unit of depth of every penetrating
    /// sensor and primitive.
    pub depth: f32,
    /// Sensors deeper than the allowance.
    pub penetrating: u32,
    /// How deep the deepest sensor sphere reaches into the object, metres (0 if none
    /// touches it).
    pub max_penetration_m: f32,
    /// Collision primitives (capsules, palm) deeper than the allowance.
    pub colliding: u32,
    /// How deep the deepest point of the hand (every sensor and primitive) reaches
    /// into the object, metres.
    pub hand_penetration_m: f32,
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
    /// The metric with another posture log-density (against `log_tau`): the
    /// feasibility penalty and the total follow, as [`score`] would give them.
    pub fn with_density(mut self, log_density: f32, log_tau: f32, config: &MetricConfig) -> Metric {
        self.total -= self.feasibility;
        self.log_density = Some(log_density);
        self.feasibility = config.feasibility(log_density, log_tau);
        self.total += self.feasibility;
        self
    }
}

impl Metric {
    /// The metric with a feasibility penalty of at least `penalty` (a second test of
    /// naturalness, such as the closed posture's own density): the total follows.
    pub fn with_feasibility_at_least(mut self, penalty: f32) -> Metric {
        if penalty > self.feasibility {
            self.total += penalty - self.feasibility;
            self.feasibility = penalty;
        }
        self
    }
}

/// Sensor contacts a sound grasp has at least.
pub const MIN_CONTACTS: u32 = 3;
/// Opposition groups those contacts come from at least.
pub const MIN_CONTACT_GROUPS: u32 = 2;

impl Metric {
    /// A grasp that holds: no sensor and no part of the hand deeper than the
    /// allowance, at least [`MIN_CONTACTS`] sensor contacts from at least
    /// [`MIN_CONTACT_GROUPS`] opposition groups, and (with a grasp space) a natural
    /// posture.
    pub fn is_sound(&self) -> bool {
        self.penetrating == 0
            && self.colliding == 0
            && self.contacts >= MIN_CONTACTS
            && self.contact_groups >= MIN_CONTACT_GROUPS
            && self.feasibility == 0.0
    }
}

/// M from the readings: the part of the metric the GPU's score shader twins.
/// `groups[i]` is sensor `i`'s opposition group.
pub fn score(
    readings: &[SensorReading],
    collisions: &[CollisionReading],
    groups: &[Group],
    pairs: &[[usize; 2]],
    config: &MetricConfig,
    terms: &PostureTerms,
) -> Metric {
    let mut m = Metric::default();
    let cone = config.cone_angle();
    for &[i, j] in pairs {
        let (a, b) = (&readings[i], &readings[j]);
        let [ai, aj] = pair_angles(a, b);
        m.distance += (a.gap + b.gap) / config.distance_unit_m;
        m.angle += ai + aj;
        m.penetration += config.penetration_penalty * (a.penetrating as u32 + b.penetrating as u32) as f32;
        if ai < cone && aj < cone {
            m.pairs_in_cone += 1;
            let touching = |r: &SensorReading| r.gap <= config.contact_tolerance_m && !r.penetrating;
            if touching(a) && touching(b) {
                m.stable_pairs += 1;
            }
        }
    }
    let mut depth = 0.0;
    let mut groups_touching = [false; 3];
    for (r, g) in readings.iter().zip(groups) {
        if r.penetrating {
            m.penetrating += 1;
            depth += r.depth;
        }
        m.max_penetration_m = m.max_penetration_m.max(r.depth);
        if r.gap <= config.contact_tolerance_m {
            m.contacts += 1;
            groups_touching[g.index()] = true;
        }
    }
    m.hand_penetration_m = m.max_penetration_m;
    for c in collisions {
        if c.penetrating {
            m.colliding += 1;
            m.penetration += config.penetration_penalty;
            depth += c.depth;
        }
        m.hand_penetration_m = m.hand_penetration_m.max(c.depth);
    }
    m.depth = config.depth_weight * depth / config.distance_unit_m;
    m.contact_groups = groups_touching.iter().filter(|&&t| t).count() as u32;
    m.joint_limit = terms.joint_limit(config);
    m.joints_out_of_range = terms.joints_out_of_range;
    m.log_density = terms.density.map(|d| d.0);
    m.feasibility = terms.feasibility(config);
    m.total = m.distance + m.angle + m.penetration + m.depth + m.joint_limit + m.feasibility;
    m
}

/// One grasp evaluated: every sensor's and collision primitive's reading, and the
/// metric.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Evaluation {
    pub sensors: Vec<SensorReading>,
    /// The hand's collision primitives: its 15 capsules in joint order, then the palm.
    pub collisions: Vec<CollisionReading>,
    /// Each pair's two angles, radians, in the hand's pair order.
    pub angles: Vec<[f32; 2]>,
    pub metric: Metric,
}
