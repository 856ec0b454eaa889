//! Scoring grasps one has (records of a file, grasps given in Python): every grasp
//! on its own hand, on the pairs of its grasp type ([`crate::space::scoring_hand`]),
//! one evaluator per hand and type over all of that group's grasps, every sensor's
//! reading and every collision primitive's kept; and the evaluation as the JSON that
//! `graspforge eval --json` prints.

use serde_json::{Map, Value};

use super::{Backend, Batch, EvalError, Intrinsics, Scene};
use crate::hand::{Group, Hand, Posture, WristPose};
use crate::mesh::Surface;
use crate::metric::{Evaluation, MetricConfig, pair_angles};
use crate::space::scoring_hand;

/// A grasp to score: its hand (as drawn, all pairs), grasp type and pose.
pub struct Graded<'a> {
    pub hand: &'a Hand,
    /// The grasp type's name (`all`: every pair).
    pub grasp_type: &'a str,
    pub posture: Posture,
    pub wrist: WristPose,
}

/// Every grasp's evaluation, in order, and per group of hand and grasp type the
/// evaluator that scored it (`"default-right (all): evaluated on ..."`).
pub fn evaluate_all(
    grasps: &[Graded<'_>],
    surface: &Surface,
    config: MetricConfig,
    backend: Backend,
) -> Result<(Vec<Evaluation>, Vec<String>), EvalError> {
    let mut results: Vec<Option<Evaluation>> = vec![None; grasps.len()];
    // Groups by the hand itself (two files may share an id) and the grasp type, in
    // the order of the hands' ids and types.
    fn key<'a>(g: &Graded<'a>) -> (&'a str, usize, &'a str) {
        (g.hand.id.as_str(), g.hand as *const Hand as usize, g.grasp_type)
    }
    let mut groups: Vec<(&str, usize, &str)> = grasps.iter().map(key).collect();
    groups.sort();
    groups.dedup();
    let mut described = Vec::with_capacity(groups.len());
    for group in groups {
        let (id, _, grasp_type) = group;
        let idx: Vec<usize> = (0..grasps.len()).filter(|&i| key(&grasps[i]) == group).collect();
        let hand = scoring_hand(grasps[idx[0]].hand, grasp_type);
        let hand = hand.as_ref();
        let postures: Vec<Posture> = idx.iter().map(|&i| grasps[i].posture).collect();
        let wrists: Vec<WristPose> = idx.iter().map(|&i| grasps[i].wrist).collect();
        let scene = Scene {
            surface,
            hand,
            space: None,
            config,
        };
        let mut evaluator = super::open(backend, scene)?;
        let out = evaluator.evaluate(&Batch::new(Intrinsics::Postures(&postures), &wrists), true)?;
        let readings = out.sensors.expect("sensors were asked for");
        let all_collisions = out.collisions.expect("collisions come with the sensors");
        let s = hand.sensors.len();
        let np = crate::hand::collision::PRIMITIVE_COUNT;
        for (k, &i) in idx.iter().enumerate() {
            let sensors = readings[k * s..(k + 1) * s].to_vec();
            let angles = hand
                .pairs
                .iter()
                .map(|p| pair_angles(&sensors[p.sensors[0]], &sensors[p.sensors[1]]))
                .collect();
            results[i] = Some(Evaluation {
                sensors,
                collisions: all_collisions[k * np..(k + 1) * np].to_vec(),
                angles,
                metric: out.metrics[k],
            });
        }
        described.push(format!("{id} ({grasp_type}): evaluated on {}", evaluator.describe()));
    }
    let results = results
        .into_iter()
        .map(|r| r.expect("every grasp is in a group"))
        .collect();
    Ok((results, described))
}

#[derive(serde::Serialize)]
struct SensorOut<'a> {
    name: &'a str,
    group: Group,
    center: [f32; 3],
    radius: f32,
    closest_point: [f32; 3],
    normal: [f32; 3],
    signed_distance: f32,
    gap: f32,
    depth: f32,
    penetrating: bool,
}

#[derive(serde::Serialize)]
struct CollisionOut {
    /// The segment's joint (its capsule runs to the next joint or the tip), or "palm".
    name: &'static str,
    radius: f32,
    found: bool,
    signed_distance: f32,
    on_core: Option<[f32; 3]>,
    on_mesh: Option<[f32; 3]>,
    gap: Option<f32>,
    depth: f32,
    penetrating: bool,
}

/// The fields `graspforge eval --json` adds to a grasp's record: `metric`,
/// `sensors` (each reading, named), `collisions` (each primitive, named),
/// `penetration_allowance_m`, `pairs` (the scored pairs' sensor indices) and
/// `angles`. `hand` is the hand as drawn; the pairs are its grasp type's.
pub fn evaluation_fields(
    e: &Evaluation,
    hand: &Hand,
    grasp_type: &str,
    config: &MetricConfig,
) -> serde_json::Result<Map<String, Value>> {
    let hand = scoring_hand(hand, grasp_type);
    let hand = hand.as_ref();
    let mut obj = Map::new();
    obj.insert("metric".into(), serde_json::to_value(e.metric)?);
    let sensors: Vec<SensorOut> = e
        .sensors
        .iter()
        .zip(&hand.sensors)
        .map(|(r, s)| SensorOut {
            name: &s.name,
            group: s.group,
            center: r.center.to_array(),
            radius: r.radius,
            closest_point: r.closest_point.to_array(),
            normal: r.normal.to_array(),
            signed_distance: r.signed_distance,
            gap: r.gap,
            depth: r.depth,
            penetrating: r.penetrating,
        })
        .collect();
    obj.insert("sensors".into(), serde_json::to_value(sensors)?);
    let collisions: Vec<CollisionOut> = e
        .collisions
        .iter()
        .enumerate()
        .map(|(k, c)| CollisionOut {
            name: crate::hand::JOINT_NAMES.get(k).copied().unwrap_or("palm"),
            radius: c.radius,
            found: c.found,
            signed_distance: c.signed_distance,
            on_core: c.found.then(|| c.on_core.to_array()),
            on_mesh: c.found.then(|| c.on_mesh.to_array()),
            gap: c.gap,
            depth: c.depth,
            penetrating: c.penetrating,
        })
        .collect();
    obj.insert("collisions".into(), serde_json::to_value(collisions)?);
    obj.insert("penetration_allowance_m".into(), config.penetration_allowance_m.into());
    let pairs: Vec<[usize; 2]> = hand.pairs.iter().map(|p| p.sensors).collect();
    obj.insert("pairs".into(), serde_json::to_value(pairs)?);
    obj.insert("angles".into(), serde_json::to_value(&e.angles)?);
    Ok(obj)
}
