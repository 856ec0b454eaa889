//! Thumbnails on the adapter (lavapipe in CI): deterministic, not blank, showing the
//! hand and the object. Fails, not skips, without an adapter (set
//! GRASPFORGE_SKIP_GPU_TESTS=1 to skip explicitly).

use crate::common;
use common::shared;

use glam::Vec3;
use graspforge::eval::throughput::random_posture;
use graspforge::gpu::GpuContext;
use graspforge::hand::shape::posed_hand;
use graspforge::hand::{Hand, Side, WristPose};
use graspforge::mesh::{self, LoadOptions};
use graspforge::render::thumbnail::{Thumbnailer, contact_sheet};
use rand::SeedableRng;

#[test]
fn thumbnails_are_deterministic_and_show_hand_and_object() {
    if common::gpu_tests_skipped() {
        return;
    }
    let ctx = || GpuContext::new_primary().unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}"));
    let (bottle, _) = mesh::load_demo(&LoadOptions::default()).unwrap();
    let hand = Hand::default_right();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(2);
    let posture = random_posture(&hand, &mut rng);
    let wrist = WristPose::facing(hand.palm().0, Vec3::NEG_Z, Vec3::new(0.05, 0.0, 0.1), Vec3::NEG_X, 0.4);
    let surface = posed_hand(&hand, &posture, &wrist);
    let mut a = Thumbnailer::with_context(ctx(), &bottle, 256).unwrap();
    let view = Thumbnailer::back_view(&wrist, Side::Right);
    let first = a.render(&surface, &wrist, view).unwrap();
    let again = a.render(&surface, &wrist, view).unwrap();
    let fresh = Thumbnailer::with_context(ctx(), &bottle, 256)
        .unwrap()
        .render(&surface, &wrist, view)
        .unwrap();
    assert_eq!(first.dimensions(), (256, 256));
    assert_eq!(first.as_raw(), again.as_raw(), "the same input renders the same pixels");
    assert_eq!(first.as_raw(), fresh.as_raw(), "and on a new device too");
    let png = |img: &image::RgbImage| {
        let mut bytes = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
            .unwrap();
        bytes
    };
    assert_eq!(png(&first), png(&fresh), "same PNG bytes");
    // Not blank: hand-coloured and object-coloured pixels, by hue (shading scales both).
    let (mut skin, mut object, mut background) = (0, 0, 0);
    for p in first.pixels() {
        let [r, g, b] = p.0.map(|c| c as f32);
        if p.0 == [255, 255, 255] {
            background += 1;
        } else if r > g * 1.15 && g > b * 1.1 {
            skin += 1;
        } else if (b - r).abs() < 0.15 * b + 8.0 && b >= r {
            object += 1;
        }
    }
    assert!(skin > 2_000, "{skin} hand pixels");
    assert!(object > 500, "{object} object pixels");
    assert!(
        background > 10_000 && background < 60_000,
        "{background} background pixels"
    );
    let sheet = contact_sheet(&[first.clone(), first.clone(), first], 2);
    assert_eq!(sheet.dimensions(), (2 * 260 + 4, 2 * 260 + 4));
}

#[test]
fn a_gltf_hand_is_skinned_on_the_gpu() {
    if common::gpu_tests_skipped() {
        return;
    }
    let path = shared("hands/webxr-generic-hand/right.glb");
    let g = graspforge::hand::gltf_hand::GltfHand::load(&path, None).unwrap();
    let ctx = GpuContext::new_primary().unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}"));
    let mut t = Thumbnailer::with_context(ctx, &graspforge::mesh::Mesh::default(), 128).unwrap();
    let wrist = WristPose::default();
    let shot = |t: &mut Thumbnailer, p: &graspforge::hand::Posture| {
        let pose = g.hand.forward(p);
        let bounds: Vec<Vec3> = pose
            .positions
            .iter()
            .chain(&pose.tips)
            .copied()
            .chain([Vec3::ZERO])
            .collect();
        t.render_skinned(
            &g.skin,
            &g.skin.joint_matrices(&g.hand, p, &wrist),
            &bounds,
            &wrist,
            Thumbnailer::back_view(&wrist, Side::Right),
        )
        .unwrap()
    };
    let rest = shot(&mut t, &[0.0; graspforge::hand::POSTURE_LEN]);
    assert_eq!(
        rest.as_raw(),
        shot(&mut t, &[0.0; graspforge::hand::POSTURE_LEN]).as_raw()
    );
    let skin = |img: &image::RgbImage| img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    assert!(skin(&rest) > 1_500, "{} hand pixels", skin(&rest));
    // Curling the fingers changes the picture.
    let mut fist = [0.0f32; graspforge::hand::POSTURE_LEN];
    for j in 0..12 {
        fist[3 * j..3 * j + 3].copy_from_slice(&(g.hand.joints[j].axes.flexion * 1.2).to_array());
    }
    let curled = shot(&mut t, &fist);
    let differ = rest.pixels().zip(curled.pixels()).filter(|(a, b)| a != b).count();
    assert!(differ > 500, "{differ} pixels changed");
    // In the file's rest pose the skinning matrices are the wrist pose: identity here.
    for m in g.skin.joint_matrices(&g.hand, &g.rest_posture, &wrist) {
        assert!(m.abs_diff_eq(glam::Mat4::IDENTITY, 1e-5), "{m:?}");
    }
}
