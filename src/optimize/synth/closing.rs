//! Closing a round's optima (twice: as found and from the open hand), scoring them on
//! the full object, and settling a rig's grasps on its skin.

use rayon::prelude::*;

use super::selection::{Candidate, Pool};
use super::types::*;
use crate::eval::{Batch, EvalError, Evaluator, Intrinsics};
use crate::hand::collision::PRIMITIVE_COUNT;
use crate::hand::{Posture, WristPose};
use crate::mesh::centre::Extent;
use crate::metric::epsilon::{CONE_EDGES, epsilon, grasp_contacts};
use crate::metric::{CollisionReading, Metric, SensorReading};
use crate::optimize::close::{Closing, Start, Synergy, close};
use crate::optimize::skin::{SkinProbe, SkinReading};

/// One closed grasp, scored on the full object.
pub(super) struct Closed {
    posture: Posture,
    wrist: WristPose,
    closing: Closing,
    metric: Metric,
    sensors: Vec<SensorReading>,
    collisions: Vec<CollisionReading>,
    /// Whether its epsilon matters: it is sound (with a rig, its sensors touch as a
    /// sound one's do: the skin decides the rest).
    wants_epsilon: bool,
    /// NaN until [`Closed::with_epsilon`] (and for ever when it does not matter: an
    /// unsound one kept gets its epsilon at the end, see `synthesize`).
    epsilon: f64,
}

impl Closed {
    /// Sound and in force closure.
    fn holds(&self) -> bool {
        self.metric.is_sound() && self.epsilon > 0.0
    }

    /// With its epsilon, when it matters and is not known yet.
    fn with_epsilon(mut self, input: &SynthInput, extent: &Extent) -> Closed {
        if self.wants_epsilon && self.epsilon.is_nan() {
            self.epsilon = grasp_epsilon(input, extent, &self.sensors, &self.posture, &self.wrist);
        }
        self
    }
}

/// The Ferrari–Canny epsilon of a grasp's contacts on the object: its sensors' and
/// its capsule hand's ([`grasp_contacts`]).
pub(super) fn grasp_epsilon(
    input: &SynthInput,
    extent: &Extent,
    sensors: &[SensorReading],
    posture: &Posture,
    wrist: &WristPose,
) -> f64 {
    let contacts = grasp_contacts(
        sensors,
        input.surface,
        input.hand,
        posture,
        wrist,
        input.metric.contact_tolerance_m,
    );
    epsilon(
        &contacts,
        extent.centre,
        extent.radius,
        input.metric.friction,
        CONE_EDGES,
    )
}

/// Closes the optima `which` of `decoded` from `start` and scores them: the metric
/// (natural when the searched point is) and every reading; the epsilon is left to
/// [`Closed::with_epsilon`].
pub(super) fn close_batch(
    input: &SynthInput,
    evaluator: &mut dyn Evaluator,
    decoded: &[(Vec<f32>, WristPose)],
    which: &[usize],
    start: Start,
) -> Result<Vec<Closed>, EvalError> {
    // Closing needs many small queries: on the proxy, when there is one, pressing
    // shallower by its deviation; the closed grasps are scored on the object.
    let (surface, deviation_m) = input.proxy.map_or((input.surface, 0.0), |p| (p.surface, p.deviation_m));
    let synergy = Synergy::human(input.hand);
    let closed: Vec<(Posture, WristPose, Closing)> = which
        .par_iter()
        .map(|&i| {
            let (c, w) = &decoded[i];
            let x: Vec<f64> = c.iter().map(|&v| v as f64).collect();
            close(
                surface,
                deviation_m,
                input.hand,
                &synergy,
                Some(input.space),
                &input.space.pca.reproject(&x),
                w,
                &input.metric,
                start,
            )
        })
        .collect();
    if closed.is_empty() {
        return Ok(Vec::new());
    }
    let postures: Vec<Posture> = closed.iter().map(|c| c.0).collect();
    let wrists: Vec<WristPose> = closed.iter().map(|c| c.1).collect();
    let out = evaluator.evaluate(&Batch::new(Intrinsics::Postures(&postures), &wrists), true)?;
    let readings = out.sensors.expect("sensors were asked for");
    let collisions = out.collisions.expect("collisions come with the sensors");
    let s = input.hand.sensors.len();
    let log_tau = input.space.log_tau as f32;
    Ok(closed
        .into_par_iter()
        .enumerate()
        .map(|(k, (posture, wrist, closing))| {
            let x: Vec<f64> = decoded[which[k]].0.iter().map(|&v| v as f64).collect();
            // Natural when the searched point is and the closed posture, all 45 numbers,
            // is inside the model's full density.
            let closed_penalty = input.metric.feasibility(
                input.space.full_log_density(&posture) as f32,
                input.space.full_log_tau() as f32,
            );
            let metric = out.metrics[k]
                .with_density(input.space.log_density(&x) as f32, log_tau, &input.metric)
                .with_feasibility_at_least(closed_penalty);
            let sensors = readings[k * s..(k + 1) * s].to_vec();
            let collisions = collisions[k * PRIMITIVE_COUNT..(k + 1) * PRIMITIVE_COUNT].to_vec();
            // Force closure matters only for a sound grasp (with a rig, one whose
            // sensors touch as a sound one's do: the skin decides the rest).
            let plausible = input.skin.is_some()
                && metric.feasibility == 0.0
                && metric.contacts >= crate::metric::MIN_CONTACTS
                && metric.contact_groups >= crate::metric::MIN_CONTACT_GROUPS;
            Closed {
                posture,
                wrist,
                closing,
                wants_epsilon: metric.is_sound() || plausible,
                metric,
                epsilon: f64::NAN,
                sensors,
                collisions,
            }
        })
        .collect())
}

/// Closes each optimum twice (see [`crate::optimize::close`]; on the proxy when there is one):
/// as the search found it, and from the open hand with the palm brought to the object
/// ([`Start::OpenFingers`], the power grasp); both are scored on the full object with
/// every reading and the better kept: the one that meets `require` (sound, in force
/// closure), else the sound one, else the lower M. A closed grasp is natural when the
/// grasp-space point the search found is and the closed posture itself, all 45
/// numbers, is inside the model's full density; that density is kept beside it.
pub(super) fn close_and_score(
    input: &SynthInput,
    extent: &Extent,
    require: Require,
    evaluator: &mut dyn Evaluator,
    decoded: Vec<(Vec<f32>, WristPose)>,
    runs: Vec<(usize, usize)>,
    pool: &mut Pool,
) -> Result<(), EvalError> {
    let all: Vec<usize> = (0..decoded.len()).collect();
    let as_found = close_batch(input, evaluator, &decoded, &all, Start::AsFound)?;
    let open = close_batch(input, evaluator, &decoded, &all, Start::OpenFingers)?;
    let rank = |c: &Closed| {
        let meets = match require {
            Require::Sound => c.metric.is_sound(),
            Require::ForceClosure | Require::Hold => c.holds(),
        };
        (!meets, !c.metric.is_sound(), c.metric.total)
    };
    // At best (in force closure, were it sound), without its epsilon.
    let at_best = |c: &Closed| {
        let sound = c.metric.is_sound();
        (!sound, !sound, c.metric.total)
    };
    // The better of the two (the one found on a tie), each one's epsilon (its hull, the
    // costly part) taken only where it can change the choice: first the one that is
    // better at best, then the other's only when it could still win.
    let pairs: Vec<(Closed, Closed)> = as_found.into_iter().zip(open).collect();
    let closed: Vec<Closed> = pairs
        .into_par_iter()
        .map(|(a, b)| {
            if at_best(&b) < at_best(&a) {
                let b = b.with_epsilon(input, extent);
                if rank(&b) < at_best(&a) {
                    return b;
                }
                let a = a.with_epsilon(input, extent);
                return if rank(&b) < rank(&a) { b } else { a };
            }
            let a = a.with_epsilon(input, extent);
            if at_best(&b) >= rank(&a) {
                return a;
            }
            let b = b.with_epsilon(input, extent);
            if rank(&b) < rank(&a) { b } else { a }
        })
        .collect();
    let tol = input.metric.contact_tolerance_m;
    for (((coords, _), c), (run, evaluations)) in decoded.into_iter().zip(closed).zip(runs) {
        let outside_aoi = input.aoi.as_ref().is_some_and(|aoi| {
            c.sensors
                .iter()
                .any(|r| r.gap <= tol && r.closest_point.distance(aoi.center) > aoi.radius)
        });
        pool.rows.push(Candidate {
            grasp: Synthesized {
                coords,
                closed_log_density: input.space.full_log_density(&c.posture) as f32,
                posture: c.posture,
                wrist: c.wrist,
                metric: c.metric,
                sensors: c.sensors,
                collisions: c.collisions,
                closing: c.closing,
                epsilon: c.epsilon,
                held: None,
                skin: None,
                evaluations,
                run,
            },
            outside_aoi,
        });
    }
    Ok(())
}

/// Settles the pooled grasps `which` on the rig's skin ([`crate::optimize::skin::settle`], on
/// the full object) and scores them again there: posture, wrist, every reading, the
/// closed density; their epsilon is the skin's contacts'.
pub(super) fn settle_on_skin(
    input: &SynthInput,
    extent: &Extent,
    probe: &SkinProbe,
    evaluator: &mut dyn Evaluator,
    which: &[usize],
    pool: &mut Pool,
) -> Result<(), EvalError> {
    let synergy = Synergy::human(input.hand);
    let settled: Vec<(Posture, WristPose, SkinReading)> = which
        .par_iter()
        .map(|&i| {
            let g = &pool.rows[i].grasp;
            crate::optimize::skin::settle(
                input.surface,
                extent,
                input.hand,
                probe,
                &synergy,
                Some(input.space),
                &g.posture,
                &g.wrist,
                &input.metric,
            )
        })
        .collect();
    let postures: Vec<Posture> = settled.iter().map(|s| s.0).collect();
    let wrists: Vec<WristPose> = settled.iter().map(|s| s.1).collect();
    let out = evaluator.evaluate(&Batch::new(Intrinsics::Postures(&postures), &wrists), true)?;
    let readings = out.sensors.expect("sensors were asked for");
    let collisions = out.collisions.expect("collisions come with the sensors");
    let (s, np) = (input.hand.sensors.len(), PRIMITIVE_COUNT);
    let log_tau = input.space.log_tau as f32;
    for (k, (&i, (posture, wrist, reading))) in which.iter().zip(settled).enumerate() {
        let g = &mut pool.rows[i].grasp;
        let x: Vec<f64> = g.coords.iter().map(|&v| v as f64).collect();
        let closed_penalty = input.metric.feasibility(
            input.space.full_log_density(&posture) as f32,
            input.space.full_log_tau() as f32,
        );
        g.metric = out.metrics[k]
            .with_density(input.space.log_density(&x) as f32, log_tau, &input.metric)
            .with_feasibility_at_least(closed_penalty);
        g.posture = posture;
        g.wrist = wrist;
        g.closed_log_density = input.space.full_log_density(&posture) as f32;
        g.sensors.copy_from_slice(&readings[k * s..(k + 1) * s]);
        g.collisions.copy_from_slice(&collisions[k * np..(k + 1) * np]);
        g.epsilon = reading.epsilon;
        g.skin = Some(reading);
    }
    Ok(())
}
