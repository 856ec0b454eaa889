//! The CPU evaluator and the CPU twins of the evaluator's kernels, with the same names
//! and the same data in and out: [`kinematics`] (shaders/kinematics.wgsl), [`sensors`]
//! (shaders/sensors.wgsl), [`collide`] (shaders/collide.wgsl) and [`score`]
//! (shaders/score.wgsl). They are the reference the GPU is tested against, and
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

/// Twin of score.wgsl: the metric of one candidate.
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
/// posture's log-density and log tau. When the metric without the collision terms
/// (which only add) already reaches `bound`, the collision queries are skipped and
/// that lower bound returned, with no collision readings.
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
    let sensors = sensors(scene, &placed.centres);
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
    fn describe(&self) -> String {
        format!("cpu: {} threads", rayon::current_num_threads())
    }

    fn evaluate(&mut self, batch: &Batch, want_sensors: bool) -> Result<Evaluated, EvalError> {
        check_batch(&self.scene, batch)?;
        let t = std::time::Instant::now();
        let bound = |i: usize| match batch.bounds {
            Some(b) if !want_sensors => b[i],
            _ => f32::INFINITY,
        };
        let all: Vec<Evaluation> = (0..batch.len())
            .into_par_iter()
            .map(|i| self.one_bounded(batch, i, bound(i)))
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
