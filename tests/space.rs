//! The grasp space: PCA, EM, BIC, continuity, importers, model files, the defaults.

use crate::common;
use common::{shared, tempdir};

use std::path::Path;

use glam::Vec3;
use graspforge::hand::posture::exp_map;
use graspforge::hand::{Hand, POSTURE_LEN, Posture};
use graspforge::space::gmm::{self, EmConfig, Samples};
use graspforge::space::import::{bvh, exp_map as expmap_csv, glove, mano};
use graspforge::space::pca::{Pca, make_continuous};
use graspforge::space::{GraspType, ModelSet, TrainConfig, synthetic, train};
use rand::{Rng, SeedableRng};

fn normal(rng: &mut impl Rng) -> f64 {
    let u: f64 = rng.random_range(f64::EPSILON..1.0);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * rng.random::<f64>()).cos()
}

#[test]
fn pca_recovers_a_known_covariance() {
    // A random orthonormal basis of R^45 (Gram-Schmidt) and known variances.
    let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
    let mut basis: Vec<Vec<f64>> = Vec::new();
    while basis.len() < POSTURE_LEN {
        let mut v: Vec<f64> = (0..POSTURE_LEN).map(|_| normal(&mut rng)).collect();
        for b in &basis {
            let d: f64 = v.iter().zip(b).map(|(x, y)| x * y).sum();
            v.iter_mut().zip(b).for_each(|(x, y)| *x -= d * y);
        }
        let n = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        basis.push(v.into_iter().map(|x| x / n).collect());
    }
    let variances: Vec<f64> = (0..POSTURE_LEN).map(|i| 0.5 * 0.6f64.powi(i as i32)).collect();
    let mean: Vec<f64> = (0..POSTURE_LEN).map(|i| 0.01 * i as f64).collect();
    let n = 40_000;
    let data: Vec<Posture> = (0..n)
        .map(|_| {
            let mut p = [0f32; POSTURE_LEN];
            let z: Vec<f64> = variances.iter().map(|v| v.sqrt() * normal(&mut rng)).collect();
            for k in 0..POSTURE_LEN {
                p[k] = (mean[k] + (0..POSTURE_LEN).map(|i| z[i] * basis[i][k]).sum::<f64>()) as f32;
            }
            p
        })
        .collect();
    let pca = Pca::fit(&data, 3);
    for i in 0..3 {
        assert!(
            (pca.variances[i] / variances[i] - 1.0).abs() < 0.05,
            "variance {i}: {} vs {}",
            pca.variances[i],
            variances[i]
        );
        let dot: f64 = pca.components[i].iter().zip(&basis[i]).map(|(a, b)| a * b).sum();
        assert!(dot.abs() > 0.99, "component {i}: |cos| {}", dot.abs());
    }
    let total: f64 = variances.iter().sum();
    assert!((pca.explained_variance_ratio()[0] - variances[0] / total).abs() < 0.01);
    assert!((pca.mean[10] - 0.1).abs() < 0.01);
    // Projection and re-projection are inverse on the kept subspace.
    let x = vec![0.3, -0.2, 0.1];
    let back = pca.project(&pca.reproject(&x));
    for k in 0..3 {
        assert!((back[k] - x[k]).abs() < 1e-5);
    }
}

fn mixture_samples(seed: u64, n: usize, means: &[[f64; 2]], sds: &[[f64; 2]], weights: &[f64]) -> Vec<f64> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mut data = Vec::with_capacity(2 * n);
    for _ in 0..n {
        let mut u: f64 = rng.random();
        let mut c = 0;
        while c + 1 < weights.len() && u > weights[c] {
            u -= weights[c];
            c += 1;
        }
        data.push(means[c][0] + sds[c][0] * normal(&mut rng));
        data.push(means[c][1] + sds[c][1] * normal(&mut rng));
    }
    data
}

#[test]
fn em_recovers_a_known_three_component_mixture() {
    let means = [[0.0, 0.0], [3.0, 1.0], [-2.0, 3.0]];
    let sds = [[0.5, 0.3], [0.4, 0.8], [0.6, 0.6]];
    let weights = [0.5, 0.3, 0.2];
    let data = mixture_samples(2, 30_000, &means, &sds, &weights);
    let (g, _) = gmm::fit(&Samples { data: &data, d: 2 }, 3, 7, &EmConfig::default());
    for c in 0..3 {
        let found = (0..3)
            .min_by(|&a, &b| {
                let d = |j: usize| (g.means[j][0] - means[c][0]).powi(2) + (g.means[j][1] - means[c][1]).powi(2);
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        assert!(
            (g.weights[found] - weights[c]).abs() < 0.02,
            "weight {c}: {}",
            g.weights[found]
        );
        for k in 0..2 {
            assert!(
                (g.means[found][k] - means[c][k]).abs() < 0.05,
                "mean {c}: {:?}",
                g.means[found]
            );
            assert!((g.covariances[found][k][k].sqrt() / sds[c][k] - 1.0).abs() < 0.05);
        }
    }
    // The density integrates to about 1 over a grid.
    let h = 0.05;
    let mut total = 0.0;
    for i in 0..240 {
        for j in 0..240 {
            total += g.density(&[-6.0 + i as f64 * h, -4.0 + j as f64 * h]) * h * h;
        }
    }
    assert!((total - 1.0).abs() < 0.01, "{total}");
}

#[test]
fn bic_picks_the_true_k_on_well_separated_data() {
    for (k, means) in [
        (1usize, vec![[0.0, 0.0]]),
        (3, vec![[0.0, 0.0], [6.0, 0.0], [0.0, 6.0]]),
        (4, vec![[0.0, 0.0], [6.0, 0.0], [0.0, 6.0], [6.0, 6.0]]),
    ] {
        let sds = vec![[0.5, 0.7]; k];
        let weights = vec![1.0 / k as f64; k];
        let data = mixture_samples(k as u64, 4000, &means, &sds, &weights);
        let (g, table) = gmm::select(&Samples { data: &data, d: 2 }, 8, 3, &EmConfig::default());
        assert_eq!(g.k(), k, "BIC table {table:?}");
        assert_eq!(table.len(), 8);
    }
}

#[test]
fn exponential_maps_stay_continuous_across_pi() {
    // A joint turning steadily about a fixed axis through pi; the log map folds it back.
    let axis = Vec3::new(0.2, 0.9, 0.1).normalize();
    let angles: Vec<f32> = (0..40).map(|i| 2.6 + 0.03 * i as f32).collect();
    let mut seq: Vec<Posture> = angles
        .iter()
        .map(|&a| {
            let mut p = [0f32; POSTURE_LEN];
            let v = graspforge::hand::posture::log_map(exp_map(axis * a));
            p[..3].copy_from_slice(&v.to_array());
            p
        })
        .collect();
    let jumps = |s: &[Posture]| {
        s.windows(2)
            .filter(|w| (w[1][0] - w[0][0]).abs() + (w[1][1] - w[0][1]).abs() > 1.0)
            .count()
    };
    assert!(jumps(&seq) >= 1, "the raw maps flip at pi");
    let zeros = vec![0; seq.len()];
    let c = make_continuous(&mut seq, &zeros);
    assert_eq!(jumps(&seq), 0);
    assert!(c.flips_undone > 0);
    // The same rotations still.
    for (p, &a) in seq.iter().zip(&angles) {
        let r = exp_map(Vec3::new(p[0], p[1], p[2]));
        assert!((r - exp_map(axis * a)).abs_diff_eq(glam::Mat3::ZERO, 1e-4));
    }
    // Angles over pi are brought below it; unrelated sequences are left alone.
    let mut big = [[0f32; POSTURE_LEN]; 2];
    big[0][..3].copy_from_slice(&(axis * 4.0).to_array());
    let c = make_continuous(&mut big, &[0, 1]);
    assert_eq!(c.wrapped, 1);
    assert!((Vec3::new(big[0][0], big[0][1], big[0][2]).length() - (std::f32::consts::TAU - 4.0)).abs() < 1e-5);
}

#[test]
fn exp_map_csv_rows_are_read_skipped_or_refused() {
    let dir = tempdir("expmap");
    let row = |v: f32| vec![format!("{v}"); 45].join(",");
    let header: Vec<String> = (0..45).map(|i| format!("c{i}")).collect();
    let p = dir.join("ok.csv");
    std::fs::write(
        &p,
        format!(
            "{},type\n{},hook\n{},tip\n{}, tip\n",
            header.join(","),
            row(0.1),
            row(0.2),
            row(0.3).replacen("0.3", "nan", 1)
        ),
    )
    .unwrap();
    let d = expmap_csv::read(&p, Some("type"), None).unwrap();
    assert_eq!((d.len(), d.reports[0].rows_read, d.reports[0].rows_skipped), (2, 3, 1));
    assert_eq!(d.labels, ["hook", "tip"]);
    assert_eq!(d.postures[1][44], 0.2);
    // Without a header.
    let p = dir.join("plain.csv");
    std::fs::write(&p, format!("{}\n{}\n", row(0.1), row(0.2))).unwrap();
    assert_eq!(expmap_csv::read(&p, None, None).unwrap().len(), 2);
    // A row of the wrong length is an error naming its line.
    let p = dir.join("bad.csv");
    std::fs::write(
        &p,
        format!("{}\n{}\n{}\n", row(0.1), row(0.2), vec!["0.1"; 44].join(",")),
    )
    .unwrap();
    let err = expmap_csv::read(&p, None, None).unwrap_err().to_string();
    assert!(
        err.contains("bad.csv line 3") && err.contains("44 fields, expected 45"),
        "{err}"
    );
}

#[test]
fn the_cyberglove_recordings_import_with_the_shipped_mapping() {
    let hand = Hand::embedded_default();
    let mapping = glove::GloveMapping::parse(glove::CYBERGLOVE_MAPPING, Path::new("mapping.json")).unwrap();
    let d = glove::read(
        &shared("data/cyberglove_reach_to_grasp/reach_to_grasp.csv"),
        &mapping,
        &hand,
        None,
    )
    .unwrap();
    let r = &d.reports[0];
    assert_eq!((r.rows_read, r.rows_kept, r.rows_skipped), (55_069, 55_069, 0));
    assert_eq!(r.ignored_columns, ["palm_arch", "wrist_pitch", "wrist_yaw"]);
    assert_eq!(r.sequences, 140);
    // The closing phase flexes the fingers: the last sample of each trial has more
    // index MCP flexion than the first.
    let flex = |p: &Posture| Vec3::new(p[0], p[1], p[2]).dot(hand.joints[0].axes.flexion);
    let mut closer = 0;
    for s in 0..140u32 {
        let idx: Vec<usize> = (0..d.len()).filter(|&i| d.sequence[i] == s).collect();
        closer += (flex(&d.postures[*idx.last().unwrap()]) > flex(&d.postures[idx[0]])) as usize;
    }
    assert!(closer > 110, "{closer} of 140 trials close");
    // A mapping naming a joint that does not exist, or a column that is not there.
    let bad = glove::CYBERGLOVE_MAPPING.replacen("\"joint\": \"index_mcp\"", "\"joint\": \"index_knuckle\"", 1);
    let err = glove::GloveMapping::parse(&bad, Path::new("m.json"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("unknown joint \"index_knuckle\""), "{err}");
    let dir = tempdir("glove");
    let p = dir.join("g.csv");
    std::fs::write(&p, "subject,object,time_s,index_mcp\n1,a,0.0,0.1\n").unwrap();
    let err = glove::read(&p, &mapping, &hand, None).unwrap_err().to_string();
    assert!(
        err.contains("\"thumb_rotation\" is not in the file") || err.contains("is not in the file"),
        "{err}"
    );
}

#[test]
fn mano_poses_import_and_flex_into_the_palm() {
    let d = mano::read(
        &shared("data/ycb_affordance_mano/mano_pose_367.csv"),
        Some("feix_taxonomy"),
        graspforge::hand::Side::Right,
    )
    .unwrap();
    assert_eq!(d.len(), 367);
    assert_eq!(d.reports[0].rows_read, 367);
    assert!(d.classes().len() > 10);
    // In graspforge's frame the annotated grasps curl the fingers into the palm (-z).
    let hand = Hand::embedded_default();
    let rest = hand.forward(&[0.0; POSTURE_LEN]);
    let mut palmar = 0;
    for p in &d.postures {
        let pose = hand.forward(p);
        palmar += (0..4).filter(|&f| pose.tips[f].z < rest.tips[f].z - 0.01).count();
    }
    assert!(
        palmar as f64 > 0.8 * 4.0 * 367.0,
        "{palmar} of {} fingertips flex palmar",
        4 * 367
    );
}

/// MANO's canonical right hand points its fingers along -x (thumb +z, palm -y): read
/// so, the annotated grasps' PIP and DIP rotations turn about graspforge's own flexion
/// axes of each finger, whose tilts follow the fan of the fingers (the index's towards
/// the thumb, the little finger's away). Read with the fingers along +x they would
/// tilt the other way, 25 to 55 degrees off.
#[test]
fn mano_poses_flex_about_the_hands_own_finger_axes() {
    let d = mano::read(
        &shared("data/ycb_affordance_mano/mano_pose_367.csv"),
        None,
        graspforge::hand::Side::Right,
    )
    .unwrap();
    let hand = Hand::embedded_default();
    for f in 0..4 {
        for k in [1, 2] {
            let j = 3 * f + k;
            let mean: glam::Vec3 = d
                .postures
                .iter()
                .map(|p| glam::Vec3::new(p[3 * j], p[3 * j + 1], p[3 * j + 2]))
                .sum();
            let axis = hand.joints[j].axes.flexion;
            let off = mean.normalize().angle_between(axis).to_degrees();
            assert!(
                off < 12.0,
                "joint {j}: the mean rotation is {off:.1} degrees off the flexion axis"
            );
        }
    }
}

fn bvh_text(index_z: f64) -> String {
    let finger = |name: &str, x: f64, y: f64| {
        format!(
            "JOINT RightHand{name}1\n{{\nOFFSET {x} {y} 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n\
             JOINT RightHand{name}2\n{{\nOFFSET 4 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n\
             JOINT RightHand{name}3\n{{\nOFFSET 3 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n\
             End Site\n{{\nOFFSET 2 0 0\n}}\n}}\n}}\n}}\n"
        )
    };
    // A hand along +x with the thumb towards -z and the back of the hand +y: a BVH
    // frame that is not graspforge's.
    let body = [
        finger("Index", 9.0, 0.0).replace(" 9 0 0", " 9 0 -2"),
        finger("Middle", 9.0, 0.0),
        finger("Ring", 8.5, 0.0).replace(" 8.5 0 0", " 8.5 0 2"),
        finger("Pinky", 8.0, 0.0).replace(" 8 0 0", " 8 0 4"),
        finger("Thumb", 2.0, 0.0).replace(" 2 0 0", " 2 -1 -2.5"),
    ]
    .concat();
    let channels = 3 + 15 * 3;
    let mut frame = vec![0.0f64; channels];
    frame[3] = index_z; // RightHandIndex1 Zrotation, degrees
    let frames: String = (0..3)
        .map(|_| frame.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" ") + "\n")
        .collect();
    format!(
        "HIERARCHY\nROOT RightHand\n{{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n{body}}}\nMOTION\nFrames: 3\nFrame Time: 0.033\n{frames}"
    )
}

#[test]
fn bvh_motion_is_turned_into_postures_in_the_hand_frame() {
    let dir = tempdir("bvh");
    let p = dir.join("hand.bvh");
    std::fs::write(&p, bvh_text(30.0)).unwrap();
    let hand = Hand::embedded_default();
    let d = bvh::read(&p, None, &hand).unwrap();
    assert_eq!(d.len(), 3);
    // The file's +z is towards the thumb... it is -z here: the thumb is at -z, the back
    // of the hand +y. A rotation about the file's +z is, in the hand frame, about
    // (x, y, z)_file -> x, -z(thumb) ... : the hand frame's z (dorsal) is the file's +y,
    // its y (radial) the file's -z, so file +z is hand -y.
    let v = Vec3::new(d.postures[0][0], d.postures[0][1], d.postures[0][2]);
    assert!((v - Vec3::new(0.0, -30f32.to_radians(), 0.0)).length() < 1e-4, "{v:?}");
    for j in 1..15 {
        assert!(d.postures[0][3 * j..3 * j + 3].iter().all(|x| x.abs() < 1e-6));
    }
    // An unknown joint in a name map, and a file without a hand.
    let map = dir.join("map.json");
    let joints: Vec<String> = graspforge::hand::JOINT_NAMES
        .iter()
        .map(|n| format!("\"{n}\": \"{n}\""))
        .collect();
    std::fs::write(
        &map,
        format!(
            "{{\"format\": \"graspforge-bvh-mapping\", \"version\": 1, \"wrist\": \"RightHand\", \"joints\": {{{}}}}}",
            joints.join(",")
        ),
    )
    .unwrap();
    let m = bvh::BvhNameMap::load(&map).unwrap();
    let err = bvh::read(&p, Some(&m), &hand).unwrap_err().to_string();
    assert!(err.contains("no joint \"index_mcp\""), "{err}");
    let p2 = dir.join("nohand.bvh");
    std::fs::write(&p2, bvh_text(0.0).replace("RightHand", "Bone")).unwrap();
    let err = bvh::read(&p2, None, &hand).unwrap_err().to_string();
    assert!(err.contains("no hand found"), "{err}");
    let p3 = dir.join("short.bvh");
    let text = bvh_text(0.0);
    std::fs::write(&p3, &text[..text.len() - 20]).unwrap();
    assert!(bvh::read(&p3, None, &hand).unwrap_err().to_string().contains("frame 2"));
}

#[test]
fn the_default_models_are_reproduced_from_the_generator_and_seed() {
    let shipped =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/default.json")).unwrap();
    let trained = graspforge::space::default_model_set();
    assert!(
        trained.to_json() == shipped,
        "assets/models/default.json is stale: regenerate it with \
         `cargo run --release -- train --format synthetic -o assets/models/default.json`"
    );
    // The same on one thread.
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let hand = Hand::embedded_default();
    let demos = synthetic::generate(&hand, &Default::default(), synthetic::DEFAULT_SEED);
    let cyl = demos.of_class("cylindrical");
    let a = one.install(|| train(&cyl, &hand, "cylindrical", &TrainConfig::default()).unwrap());
    assert_eq!(&a, trained.get(Some("cylindrical"), Path::new("x")).unwrap());
    // One model per Schlesinger type besides the general one.
    let set = ModelSet::embedded_default();
    assert_eq!(set.models.len(), 7);
    for t in GraspType::ALL {
        assert!(set.get(Some(t.name()), Path::new("x")).is_ok(), "{}", t.name());
    }
    // tau: about 1% of the general model's training postures (every type's but the
    // hook's) fall below it.
    let all = set.get(None, Path::new("x")).unwrap();
    let general = demos.general();
    let mut below = general.postures.clone();
    graspforge::space::pca::make_continuous(&mut below, &general.sequence);
    let share = below
        .iter()
        .filter(|p| all.posture_log_density(p) < all.log_tau)
        .count() as f64
        / below.len() as f64;
    assert!((share - 0.01).abs() < 0.002, "{share}");
}

#[test]
fn a_type_model_holds_postures_of_its_type() {
    let set = ModelSet::embedded_default();
    let hand = Hand::embedded_default();
    // Fresh demonstrations (another seed): the held, closed postures of each trial.
    let config = synthetic::SyntheticConfig::default();
    let demos = synthetic::generate(&hand, &config, 99);
    let per_trial = config.closing_frames + config.hold_frames + config.opening_frames;
    let closed = |t: GraspType| -> Vec<Posture> {
        (0..demos.len())
            .filter(|&i| demos.labels[i] == t.name())
            .filter(|&i| (config.closing_frames..config.closing_frames + config.hold_frames).contains(&(i % per_trial)))
            .map(|i| demos.postures[i])
            .collect()
    };
    let feasible = |model: &str, ps: &[Posture]| {
        let m = set.get(Some(model), Path::new("x")).unwrap();
        ps.iter().filter(|p| m.posture_log_density(p) >= m.log_tau).count() as f64 / ps.len() as f64
    };
    // Measured: cylindrical 0.85, tip 0.93, hook 0.95, palmar 0.77, spherical 0.80,
    // lateral 0.97 in their own type's model (its 2-D plane drops more of a type's
    // held variation since the recalibration to captured hands); 0.97 to 1.00 in the
    // general model.
    for t in GraspType::ALL {
        let ps = closed(t);
        assert!(
            feasible(t.name(), &ps) > 0.75,
            "{}: {}",
            t.name(),
            feasible(t.name(), &ps)
        );
        // The general model is not trained on hooks (see synthetic::CALIBRATION).
        if t != GraspType::Hook {
            assert!(feasible("all", &ps) > 0.9, "all on {}", t.name());
        }
    }
    // Postures decoded from a type's own space are of that type: among its training
    // samples (re-projected) that are much nearer a closed grasp than the open hand, the
    // nearest type centroid of closed postures is its own. (Feasibility of *other*
    // types' postures after projection says nothing: a 2-D plane drops what tells
    // them apart, so synthesis searches inside one type's space.)
    let dist = |a: &Posture, b: &[f32]| a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f32>();
    let centroid = |ps: &[Posture]| {
        (0..POSTURE_LEN)
            .map(|k| ps.iter().map(|p| p[k]).sum::<f32>() / ps.len() as f32)
            .collect::<Vec<f32>>()
    };
    let centroids: Vec<Vec<f32>> = GraspType::ALL.iter().map(|&t| centroid(&closed(t))).collect();
    let open: Vec<Posture> = (0..demos.len())
        .filter(|&i| i % per_trial == 0)
        .map(|i| demos.postures[i])
        .collect();
    let open = centroid(&open);
    for (ti, t) in GraspType::ALL.iter().enumerate() {
        let m = set.get(Some(t.name()), Path::new("x")).unwrap();
        let (mut right, mut total) = (0, 0);
        for x in &m.preview {
            let p = m.pca.reproject(x);
            let near = (0..6)
                .min_by(|&a, &b| dist(&p, &centroids[a]).total_cmp(&dist(&p, &centroids[b])))
                .unwrap();
            if dist(&p, &centroids[near]) < 0.25 * dist(&p, &open) {
                total += 1;
                right += (near == ti) as usize;
            }
        }
        // Cylindrical, spherical, tip and lateral grasps all curl the fingers and
        // differ mostly in how much and in the thumb, and each finger conforms to its
        // object on its own, so they share part of their closed postures; chance is 1
        // in 6 (the default models' calibration moves the flexion of every type but the
        // hook towards the knuckles, so they share more than the textbook table's did:
        // spherical 47%).
        assert!(
            total > 100 && right as f64 > 0.4 * total as f64,
            "{}: {right} of {total}",
            t.name()
        );
    }
    // And a hook is a hook: PIP flexed far more than the MCP.
    let flex = |p: &Posture, j: usize| {
        Vec3::new(p[3 * j], p[3 * j + 1], p[3 * j + 2])
            .dot(hand.joints[j].axes.flexion)
            .to_degrees()
    };
    for p in closed(GraspType::Hook) {
        assert!(flex(&p, 4) > flex(&p, 3) + 40.0);
    }
}

#[test]
fn corrupt_model_files_are_named_and_explained() {
    let good = ModelSet::embedded_default().to_json();
    let cases = [
        (good[..good.len() / 2].to_string(), "not JSON"),
        (good.replacen("\"version\": 1", "\"version\": 9", 1), "version"),
        (
            good.replacen("\"graspforge-grasp-space\"", "\"graspforge-hand\"", 1),
            "format",
        ),
        (String::new(), "not JSON"),
    ];
    for (text, needle) in cases {
        let err = ModelSet::from_json(&text, Path::new("m.json")).unwrap_err().to_string();
        assert!(err.contains("m.json") && err.contains(needle), "{needle}: {err}");
    }
    // Wrong dimensions and a covariance that is not positive definite.
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    v["models"][0]["pca"]["mean"].as_array_mut().unwrap().pop();
    let err = ModelSet::from_json(&v.to_string(), Path::new("m.json"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("44 numbers"), "{err}");
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    v["models"][0]["gmm"]["covariances"][0][0][0] = serde_json::json!(-1.0);
    let err = ModelSet::from_json(&v.to_string(), Path::new("m.json"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("not positive definite"), "{err}");
    let mut v: serde_json::Value = serde_json::from_str(&good).unwrap();
    v["models"][0]["gmm"]["means"][0]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!(0.0));
    assert!(ModelSet::from_json(&v.to_string(), Path::new("m.json")).is_err());
    let err = ModelSet::embedded_default()
        .get(Some("power"), Path::new("m.json"))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("no grasp type \"power\"") && err.contains("cylindrical"),
        "{err}"
    );
}

/// The full density counts what the projection drops: a natural posture with one
/// finger curled off the grasp space projects where the model is dense, yet the whole
/// posture is far from every demonstration.
#[test]
fn the_full_density_sees_what_the_projection_misses() {
    let set = ModelSet::embedded_default();
    let m = set.get(None, Path::new("x")).unwrap();
    let hand = Hand::embedded_default();
    let mean = m.pca.reproject(&vec![0.0; m.dims()]);
    assert!(m.is_natural(&mean) && m.posture_log_density(&mean) >= m.log_tau);
    // The index alone curled 60 degrees more at the PIP and DIP, less whatever of that
    // lies in the grasp space, so that the projection does not move at all.
    let mut curled = mean;
    for j in [1, 2] {
        hand.flex(&mut curled, j, 1.05);
    }
    let back = m.pca.reproject(&m.pca.project(&curled));
    let odd: [f32; 45] = std::array::from_fn(|k| curled[k] - (back[k] - mean[k]));
    assert!(
        m.posture_log_density(&odd) >= m.log_tau,
        "the projection alone calls it natural"
    );
    assert!(
        !m.is_natural(&odd),
        "{} < {}",
        m.full_log_density(&odd),
        m.full_log_tau()
    );
    // The trained full tau: about 1% of the training postures fall below it.
    let demos = synthetic::generate(&hand, &Default::default(), synthetic::DEFAULT_SEED);
    let general = demos.general();
    let mut ps = general.postures.clone();
    graspforge::space::pca::make_continuous(&mut ps, &general.sequence);
    let below = ps.iter().filter(|p| !m.is_natural(p)).count() as f64 / ps.len() as f64;
    assert!((below - 0.01).abs() < 0.002, "{below}");
}
