//! The CPU evaluator and the CPU twins of the evaluator's kernels, with the same names
//! and the same data in and out: [`kinematics`] (shaders/kinematics.wgsl), [`sensors`]
//! (shaders/sensors.wgsl), [`collide`] (shaders/collide.wgsl) and [`score`]
//! (shaders/score_sensors.wgsl and score.wgsl: with no collision readings, the lower
//! bound the first writes). They are the reference the GPU is tested against, and
//! [`evaluate`] composes them: the one way a grasp is scored.

use glam::Vec3;
use rayon::prelude::*;

use super::batch::{Batch, EvalError, EvalStats, Evaluated, Evaluator, Intrinsics, Scene, check_batch};
use crate::hand::collision::{Core, PRIMITIVE_COUNT, Primitive};
use crate::hand::{Group, Hand, Posture, WristPose};
use crate::mesh::Surface;
use crate::metric::{
    self, CollisionReading, Evaluation, Metric, MetricConfig, PostureTerms, SensorReading, pair_angles,
};

/// What the kinematics kernel gives for one candidate: sensor centres and the hand's
/// collision primitives in the object frame, and the posture terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Placed {
    pub centres: Vec<Vec3>,
    pub primitives: [Primitive; PRIMITIVE_COUNT],
    pub terms: PostureTerms,
}

/// Twin of kinematics.wgsl for one candidate: the sensor centres and collision
/// primitives (object frame) and the posture terms (range excess; log-density and log
/// tau for grasp-space candidates).
pub fn kinematics(scene: &Scene, posture: &Posture, coords: Option<&[f32]>, wrist: &WristPose) -> Placed {
    let hand = scene.hand;
    let pose = hand.forward(posture);
    let m = wrist.matrix();
    let centres = hand
        .sensors
        .iter()
        .map(|s| m.transform_point3(hand.sensor_center(s, &pose)))
        .collect();
    let primitives = hand.collision.place(&pose, &m);
    let (range_excess, joints_out_of_range) = hand.range_excess(posture);
    let density = match (coords, scene.space) {
        (Some(c), Some(space)) => {
            let x: Vec<f64> = c.iter().map(|&v| v as f64).collect();
            Some((space.log_density(&x) as f32, space.log_tau as f32))
        }
        _ => None,
    };
    Placed {
        centres,
        primitives,
        terms: PostureTerms {
            range_excess,
            joints_out_of_range,
            density,
        },
    }
}

/// A sensor's reading: its signed distance and closest point.
#[inline]
pub fn read_sensor(surface: &Surface, center: Vec3, radius: f32, config: &MetricConfig) -> SensorReading {
    let sd = surface.signed_distance(center);
    SensorReading::new(center, radius, sd.distance, sd.closest.point, sd.closest.normal, config)
}

/// Twin of sensors.wgsl: every sensor's reading.
pub fn sensors(scene: &Scene, centres: &[Vec3]) -> Vec<SensorReading> {
    centres
        .iter()
        .zip(&scene.hand.sensors)
        .map(|(&c, s)| read_sensor(scene.surface, c, s.radius, &scene.config))
        .collect()
}

/// How far a lower bound must pass a bound to stand for it: it sums M's terms in
/// another order than [`score`], so rounding may differ by this share.
const BOUND_ROUNDING: f32 = 1e-5;

/// [`sensors`] for a candidate whose value matters only below `bound` (see
/// [`crate::optimize::Optimizer::bounds`]): the same readings, or, as soon as the
/// posture terms and the sensors read so far ([`metric::sensor_cost`]) reach the bound,
/// that lower bound of M. Sensors are read most-paired first, and each query looks
/// only as far as the sensor's gap (or, inside, its depth) would have to be to make up
/// the rest alone ([`Surface::signed_distance_within`]): finding nothing that near
/// proves the bound, so a candidate far from where it should be costs little.
pub fn sensors_within(
    scene: &Scene,
    centres: &[Vec3],
    terms: &PostureTerms,
    bound: f32,
) -> Result<Vec<SensorReading>, f32> {
    let c = &scene.config;
    let hand = scene.hand;
    // Rounding aside, `target` is the bound.
    let target = bound + BOUND_ROUNDING * bound.abs().max(1.0);
    let mut lower = terms.joint_limit(c) + terms.feasibility(c);
    if lower >= target {
        return Err(lower);
    }
    let mut pairs = vec![0u32; hand.sensors.len()];
    for p in &hand.pairs {
        p.sensors.iter().for_each(|&i| pairs[i] += 1);
    }
    let mut order: Vec<usize> = (0..hand.sensors.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(pairs[i]));
    let mut readings: Vec<Option<SensorReading>> = vec![None; hand.sensors.len()];
    for i in order {
        let (w, r) = (pairs[i] as f32, hand.sensors[i].radius);
        let slack = target - lower;
        // Outside, a gap of (reach - r) makes up the slack; inside, a depth of
        // (r + reach) with the penalty, if that depth penetrates.
        let outside = if w > 0.0 {
            r + slack * c.distance_unit_m / w
        } else {
            f32::INFINITY
        };
        let inside = if w * c.penetration_penalty >= slack {
            0.0
        } else if c.depth_weight > 0.0 {
            (slack - w * c.penetration_penalty) * c.distance_unit_m / c.depth_weight - r
        } else {
            f32::INFINITY
        };
        let mut reach = outside.max(inside);
        if !c.penetrates(r + reach) {
            reach = f32::INFINITY;
        }
        let Some(sd) = scene.surface.signed_distance_within(centres[i], reach) else {
            return Err(target);
        };
        let reading = SensorReading::new(centres[i], r, sd.distance, sd.closest.point, sd.closest.normal, c);
        lower += metric::sensor_cost(&reading, pairs[i], c);
        if lower >= target {
            return Err(lower);
        }
        readings[i] = Some(reading);
    }
    Ok(readings
        .into_iter()
        .map(|r| r.expect("every sensor was read"))
        .collect())
}

/// The farthest any point of a core is from `p`.
fn reach(core: &Core, p: Vec3) -> f32 {
    match core {
        Core::Segment(s) => s.iter().map(|c| c.distance(p)).fold(0.0, f32::max),
        Core::Quad(q) => q.iter().map(|c| c.distance(p)).fold(0.0, f32::max),
    }
}

/// One primitive's reading: a bounded proximity query of its core
/// ([`Surface::proximity`], bound [`MetricConfig::collision_bound`]).
///
/// - When the anchor sensor's centre is inside the object, the primitive is deep in
///   it: there is no query, and its signed distance is the anchor's (its depth that of
///   the anchor's sphere grown to the primitive's radius, a lower bound).
/// - When the anchor is so far outside that no point of the core can be within the
///   bound (its distance minus the core's reach from it), there is no query.
/// - When the mesh is within the bound, the core's closest point takes its side from
///   the closest mesh point's feature (its pseudonormal, or the winding number where
///   the mesh is open), as a sensor does; a core that crosses the mesh has signed
///   distance 0.
/// - When it is not, the core is wholly outside, like its anchor (the anchor is closer
///   to the core than the bound): its signed distance is the bound.
pub fn collide_one(
    surface: &Surface,
    p: &Primitive,
    anchor: &SensorReading,
    config: &MetricConfig,
) -> CollisionReading {
    let bound = config.collision_bound(p.radius);
    let none = |s: f32| CollisionReading::new(p.radius, false, s, Vec3::ZERO, Vec3::ZERO, config);
    if anchor.signed_distance < 0.0 {
        return none(anchor.signed_distance);
    }
    if anchor.signed_distance - reach(&p.core, anchor.center) >= bound {
        return none(bound);
    }
    match surface.proximity(p.core, bound) {
        None => none(bound),
        Some(x) => {
            let s = if x.distance == 0.0 {
                0.0
            } else if surface.is_inside_near(x.on_core, x.triangle) {
                -x.distance
            } else {
                x.distance
            };
            CollisionReading::new(p.radius, true, s, x.on_core, x.on_mesh, config)
        }
    }
}

/// Twin of collide.wgsl: every collision primitive's reading.
pub fn collide(scene: &Scene, primitives: &[Primitive], readings: &[SensorReading]) -> Vec<CollisionReading> {
    primitives
        .iter()
        .map(|p| collide_one(scene.surface, p, &readings[p.anchor], &scene.config))
        .collect()
}

/// Twin of score_sensors.wgsl and score.wgsl: the metric of one candidate.
pub fn score(
    scene: &Scene,
    readings: &[SensorReading],
    collisions: &[CollisionReading],
    terms: &PostureTerms,
) -> Metric {
    let groups: Vec<Group> = scene.hand.sensors.iter().map(|s| s.group).collect();
    let pairs: Vec<[usize; 2]> = scene.hand.pairs.iter().map(|p| p.sensors).collect();
    metric::score(readings, collisions, &groups, &pairs, &scene.config, terms)
}

/// One candidate through the four twins; `density`, when given, replaces the
/// posture's log-density and log tau. With a finite `bound`, as soon as a lower bound
/// of M reaches it the rest is skipped and that lower bound returned: while reading the
/// sensors ([`sensors_within`]: no readings), or when the metric without the collision
/// terms (which only add) reaches it (no collision readings).
fn one_candidate(
    scene: &Scene,
    posture: &Posture,
    coords: Option<&[f32]>,
    wrist: &WristPose,
    density: Option<(f32, f32)>,
    bound: f32,
) -> Evaluation {
    let mut placed = kinematics(scene, posture, coords, wrist);
    if density.is_some() {
        placed.terms.density = density;
    }
    let sensors = if bound.is_finite() {
        match sensors_within(scene, &placed.centres, &placed.terms, bound) {
            Ok(s) => s,
            Err(total) => {
                return Evaluation {
                    sensors: Vec::new(),
                    collisions: Vec::new(),
                    angles: Vec::new(),
                    metric: Metric {
                        total,
                        ..Metric::default()
                    },
                };
            }
        }
    } else {
        sensors(scene, &placed.centres)
    };
    let lower = (bound.is_finite()).then(|| score(scene, &sensors, &[], &placed.terms));
    let (collisions, metric) = match lower {
        Some(m) if m.total >= bound => (Vec::new(), m),
        _ => {
            let collisions = collide(scene, &placed.primitives, &sensors);
            let metric = score(scene, &sensors, &collisions, &placed.terms);
            (collisions, metric)
        }
    };
    let angles = scene
        .hand
        .pairs
        .iter()
        .map(|p| pair_angles(&sensors[p.sensors[0]], &sensors[p.sensors[1]]))
        .collect();
    Evaluation {
        sensors,
        collisions,
        angles,
        metric,
    }
}

/// The CPU evaluator: the twins per candidate, candidates in parallel.
pub struct CpuEvaluator<'a> {
    scene: Scene<'a>,
    stats: EvalStats,
}

impl<'a> CpuEvaluator<'a> {
    pub fn new(scene: Scene<'a>) -> CpuEvaluator<'a> {
        CpuEvaluator {
            scene,
            stats: EvalStats::default(),
        }
    }

    /// One candidate, every reading.
    pub fn one(&self, batch: &Batch, i: usize) -> Evaluation {
        self.one_bounded(batch, i, f32::INFINITY)
    }

    fn one_bounded(&self, batch: &Batch, i: usize, bound: f32) -> Evaluation {
        match batch.intrinsics {
            Intrinsics::Postures(p) => one_candidate(&self.scene, &p[i], None, &batch.wrists[i], None, bound),
            Intrinsics::Coords(c) => {
                let space = self.scene.space.expect("checked: coordinates come with a space");
                let d = space.dims();
                let x = &c[i * d..(i + 1) * d];
                let xs: Vec<f64> = x.iter().map(|&v| v as f64).collect();
                one_candidate(
                    &self.scene,
                    &space.pca.reproject(&xs),
                    Some(x),
                    &batch.wrists[i],
                    None,
                    bound,
                )
            }
        }
    }
}

impl Evaluator for CpuEvaluator<'_> {
    fn backend(&self) -> crate::eval::Backend {
        crate::eval::Backend::Cpu
    }

    fn describe(&self) -> String {
        format!("cpu: {} threads", rayon::current_num_threads())
    }

    fn evaluate(&mut self, batch: &Batch, want_sensors: bool) -> Result<Evaluated, EvalError> {
        check_batch(&self.scene, batch)?;
        let t = std::time::Instant::now();
        let all: Vec<Evaluation> = (0..batch.len())
            .into_par_iter()
            .map(|i| self.one_bounded(batch, i, batch.bound(i, want_sensors)))
            .collect();
        self.stats.dispatch_s += t.elapsed().as_secs_f64();
        self.stats.candidates += batch.len() as u64;
        self.stats.submissions += 1;
        let metrics = all.iter().map(|e| e.metric).collect();
        Ok(Evaluated {
            metrics,
            sensors: want_sensors.then(|| all.iter().flat_map(|e| e.sensors.iter().copied()).collect()),
            collisions: want_sensors.then(|| all.iter().flat_map(|e| e.collisions.iter().copied()).collect()),
        })
    }

    fn stats(&self) -> EvalStats {
        self.stats
    }
}

/// Evaluates one grasp on the CPU, every reading kept: the reference.
///
/// ```
/// use glam::Vec3;
/// use graspforge::hand::{Hand, WristPose, POSTURE_LEN};
/// use graspforge::mesh::{self, Surface};
/// use graspforge::eval::cpu::evaluate;
/// use graspforge::metric::MetricConfig;
/// let (bottle, _) = mesh::load_demo(&Default::default()).unwrap();
/// let surface = Surface::new(bottle);
/// let hand = Hand::default_right();
/// let far = WristPose { rotation: Vec3::ZERO, translation: Vec3::new(1.0, 0.0, 0.0) };
/// let e = evaluate(&surface, &hand, &[0.0; POSTURE_LEN], &far, &MetricConfig::default(), None);
/// assert_eq!((e.metric.penetrating, e.metric.colliding), (0, 0));
/// assert!(e.metric.distance > 100.0 * hand.pairs.len() as f32); // a metre away from the bottle
/// ```
pub fn evaluate(
    surface: &Surface,
    hand: &Hand,
    posture: &Posture,
    wrist: &WristPose,
    config: &MetricConfig,
    density: Option<(f32, f32)>,
) -> Evaluation {
    let scene = Scene {
        surface,
        hand,
        space: None,
        config: *config,
    };
    one_candidate(&scene, posture, None, wrist, density, f32::INFINITY)
}
