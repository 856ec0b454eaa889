//! glTF scenes of grasps: they round-trip through the gltf crate and graspforge's own
//! loader, and the posed hand's surface faces outward.

mod common;
use common::{bin, tempdir};

use glam::Vec3;
use graspforge::hand::shape::{capsule, posed_hand};
use graspforge::hand::{Hand, POSTURE_LEN, WristPose};
use graspforge::io::gltf::{SceneObject, glb};
use graspforge::mesh::DisplayMesh;
use graspforge::mesh::{self, LoadOptions};

/// The signed volume enclosed (positive when the faces point outward).
fn volume(m: &DisplayMesh) -> f32 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

#[test]
fn capsules_and_the_hand_face_outward() {
    let c = capsule(Vec3::ZERO, Vec3::new(0.05, 0.0, 0.0), 0.01, 24, 6);
    let exact = std::f32::consts::PI * 0.01f32.powi(2) * 0.05 + 4.0 / 3.0 * std::f32::consts::PI * 0.01f32.powi(3);
    assert!((volume(&c) / exact - 1.0).abs() < 0.05, "{} vs {exact}", volume(&c));
    let hand = posed_hand(&Hand::default_right(), &[0.0; POSTURE_LEN], &WristPose::default());
    assert!(volume(&hand) > 0.0);
    assert_eq!(hand.positions.len(), hand.normals.len());
}

#[test]
fn a_scene_round_trips_through_the_gltf_crate_and_the_mesh_loader() {
    let (bottle, _) = mesh::load_demo(&LoadOptions::default()).unwrap();
    let hand = posed_hand(
        &Hand::default_right(),
        &[0.1; POSTURE_LEN],
        &WristPose {
            rotation: Vec3::new(0.0, 1.0, 0.0),
            translation: Vec3::new(0.1, 0.0, 0.1),
        },
    );
    let bytes = glb(&SceneObject::new(&bottle), std::slice::from_ref(&hand), &[], true);
    let g = gltf::Gltf::from_slice(&bytes).unwrap();
    let buffers = gltf::import_buffers(&g.document, None, g.blob.clone()).unwrap();
    let meshes: Vec<_> = g.document.meshes().collect();
    assert_eq!(meshes.len(), 2);
    let count = |m: &gltf::Mesh| {
        let p = m.primitives().next().unwrap();
        let r = p.reader(|b| Some(&buffers[b.index()].0[..]));
        (
            r.read_positions().unwrap().count(),
            r.read_indices().unwrap().into_u32().count() / 3,
        )
    };
    assert_eq!(count(&meshes[0]), (bottle.positions.len(), bottle.triangles.len()));
    assert_eq!(count(&meshes[1]), (hand.positions.len(), hand.triangles.len()));
    // graspforge reads its own scene back: the object and the hand, turned Y-up.
    let dir = std::env::temp_dir().join(format!("graspforge-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.glb");
    std::fs::write(&path, &bytes).unwrap();
    let (back, _) = mesh::load(&path, &LoadOptions::default()).unwrap();
    let (lo, hi) = back.bounds().unwrap();
    assert!(hi.y - lo.y > 0.19, "the 20 cm bottle stands along +y: {lo:?} {hi:?}");
    assert!(back.triangles.len() >= bottle.triangles.len());
}

#[test]
fn export_writes_a_scene_per_record() {
    let dir = tempdir("cli");
    let out = bin()
        .args(["synth", "--grasps", "3", "--budget", "100", "--backend", "cpu", "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success());
    for k in 1..=3 {
        assert!(dir.join(format!("scenes/grasp-{k:02}.glb")).is_file());
    }
    let out = bin()
        .arg("export")
        .arg(dir.join("grasps.jsonl"))
        .arg("-o")
        .arg(dir.join("exported"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_dir(dir.join("exported")).unwrap().count(), 3);
}
