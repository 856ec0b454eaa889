//! The CPU evaluator and the CPU twins of the evaluator's kernels, with the same names
//! and the same data in and out: [`kinematics`] (shaders/kinematics.wgsl), [`sensors`]
//! (shaders/sensors.wgsl) and [`score`] (shaders/score.wgsl). They are the reference
//! the GPU is tested against.

use glam::Vec3;
use rayon::prelude::*;

use super::batch::{Batch, EvalError, EvalStats, Evaluated, Evaluator, Intrinsics, Scene, check_batch};
use crate::hand::Hand;
use crate::hand::{Group, Posture, WristPose};
use crate::mesh::Surface;
use crate::metric::{self, Evaluation, Metric, MetricConfig, PostureTerms, SensorReading, pair_angles};

/// Twin of kinematics.wgsl for one candidate: the sensor centres (object frame) and
/// the posture terms (range excess; log-density and log tau for grasp-space
/// candidates).
pub fn kinematics(
    scene: &Scene,
    posture: &Posture,
    coords: Option<&[f32]>,
    wrist: &WristPose,
) -> (Vec<Vec3>, PostureTerms) {
    let centres = scene.hand.sensor_centers(posture, wrist);
    let (range_excess, joints_out_of_range) = scene.hand.range_excess(posture);
    let density = match (coords, scene.space) {
        (Some(c), Some(space)) => {
            let x: Vec<f64> = c.iter().map(|&v| v as f64).collect();
            Some((space.log_density(&x) as f32, space.log_tau as f32))
        }
        _ => None,
    };
    (
        centres,
        PostureTerms {
            range_excess,
            joints_out_of_range,
            density,
        },
    )
}

/// A sensor's reading: its signed distance and closest point.
#[inline]
pub fn read_sensor(surface: &Surface, center: Vec3, radius: f32) -> SensorReading {
    let sd = surface.signed_distance(center);
    SensorReading {
        center,
        radius,
        signed_distance: sd.distance,
        closest_point: sd.closest.point,
        normal: sd.closest.normal,
        gap: (sd.distance - radius).max(0.0),
        penetrating: sd.distance < 0.0,
    }
}

/// Twin of sensors.wgsl: every sensor's reading.
pub fn sensors(scene: &Scene, centres: &[Vec3]) -> Vec<SensorReading> {
    centres
        .iter()
        .zip(&scene.hand.sensors)
        .map(|(&c, s)| read_sensor(scene.surface, c, s.radius))
        .collect()
}

/// Twin of score.wgsl: the metric of one candidate.
pub fn score(scene: &Scene, readings: &[SensorReading], terms: &PostureTerms) -> Metric {
    let groups: Vec<Group> = scene.hand.sensors.iter().map(|s| s.group).collect();
    let pairs: Vec<[usize; 2]> = scene.hand.pairs.iter().map(|p| p.sensors).collect();
    metric::score(readings, &groups, &pairs, &scene.config, terms)
}

/// The CPU evaluator: the three twins per candidate, candidates in parallel.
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
    pub fn one(&self, batch: &Batch, i: usize) -> (Metric, Vec<SensorReading>) {
        let (posture, coords) = match batch.intrinsics {
            Intrinsics::Postures(p) => (p[i], None),
            Intrinsics::Coords(c) => {
                let space = self.scene.space.expect("checked: coordinates come with a space");
                let d = space.dims();
                let x = &c[i * d..(i + 1) * d];
                let xs: Vec<f64> = x.iter().map(|&v| v as f64).collect();
                (space.pca.reproject(&xs), Some(x))
            }
        };
        let (centres, terms) = kinematics(&self.scene, &posture, coords, &batch.wrists[i]);
        let readings = sensors(&self.scene, &centres);
        (score(&self.scene, &readings, &terms), readings)
    }
}

impl Evaluator for CpuEvaluator<'_> {
    fn describe(&self) -> String {
        format!("cpu: {} threads", rayon::current_num_threads())
    }

    fn evaluate(&mut self, batch: &Batch, want_sensors: bool) -> Result<Evaluated, EvalError> {
        check_batch(&self.scene, batch)?;
        let t = std::time::Instant::now();
        let all: Vec<(Metric, Vec<SensorReading>)> =
            (0..batch.len()).into_par_iter().map(|i| self.one(batch, i)).collect();
        self.stats.dispatch_s += t.elapsed().as_secs_f64();
        self.stats.candidates += batch.len() as u64;
        self.stats.submissions += 1;
        let (metrics, readings): (Vec<Metric>, Vec<Vec<SensorReading>>) = all.into_iter().unzip();
        Ok(Evaluated {
            metrics,
            sensors: want_sensors.then(|| readings.into_iter().flatten().collect()),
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
/// assert_eq!(e.metric.penetrating, 0);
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
    // The CPU twins of the evaluator's kernels: the one way a grasp is scored.
    let scene = Scene {
        surface,
        hand,
        space: None,
        config: *config,
    };
    let (centres, mut terms) = kinematics(&scene, posture, None, wrist);
    terms.density = density;
    let sensors = sensors(&scene, &centres);
    let metric = score(&scene, &sensors, &terms);
    let angles = hand
        .pairs
        .iter()
        .map(|p| pair_angles(&sensors[p.sensors[0]], &sensors[p.sensors[1]]))
        .collect();
    Evaluation {
        sensors,
        angles,
        metric,
    }
}
