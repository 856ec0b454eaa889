//! `cargo bench --bench render [-- --runs N --out FILE --shared DIR]`
//!
//! Thumbnail render time at 256 x 256 on bunny_146148 (N thumbnails after warm-up,
//! default 50) and library throughput over ../shared/meshes/ycb; JSON to
//! `target/bench/render.json`.
//!
//! Thumbnail render time (256 x 256, after warm-up) on a big mesh, and library
//! throughput over a folder of objects.

mod common;

use std::path::Path;
use std::time::Instant;

use rand::SeedableRng;

use graspforge::eval::Backend;
use graspforge::eval::throughput::random_candidates;
use graspforge::hand::shape::posed_hand;
use graspforge::hand::{Hand, Side};
use graspforge::library::bulk;
use graspforge::library::object::Settings;
use graspforge::mesh::{self, LoadOptions, Units};
use graspforge::optimize::synth::Require;
use graspforge::render::thumbnail::Thumbnailer;
use graspforge::space::ModelSet;

#[derive(Clone, Debug, serde::Serialize)]
pub struct RenderReport {
    pub mesh: String,
    pub triangles: usize,
    pub adapter: String,
    pub size: u32,
    pub thumbnails: usize,
    /// Mean per thumbnail after warm-up, hand upload and readback included.
    pub ms_per_thumbnail: f64,
    pub library_folder: String,
    pub library_objects: usize,
    pub library_grasps: usize,
    pub library_seconds: f64,
    /// Grasps per second, scenes and thumbnails included.
    pub library_grasps_per_s: f64,
    pub program_version: &'static str,
}

pub fn run(shared: &Path, thumbnails: usize) -> anyhow::Result<RenderReport> {
    let mesh_path = shared.join("meshes/stanford/bunny_146148.ply");
    let (m, _) = mesh::load(&mesh_path, &LoadOptions::default())?;
    let hand = Hand::embedded_default();
    let surface = graspforge::mesh::Surface::new(m.clone());
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    let cands = random_candidates(&surface, &hand, thumbnails.max(1), &mut rng);
    let hands: Vec<_> = cands
        .iter()
        .map(|c| (posed_hand(&hand, &c.posture, &c.wrist), c.wrist))
        .collect();
    let mut t = Thumbnailer::new(&m, 256)?;
    for (h, w) in hands.iter().take(3) {
        t.render(h, w, Side::Right)?;
    }
    let start = Instant::now();
    for (h, w) in &hands {
        t.render(h, w, Side::Right)?;
    }
    let ms = start.elapsed().as_secs_f64() * 1000.0 / hands.len() as f64;

    let folder = shared.join("meshes/ycb");
    let models = ModelSet::embedded_default();
    let settings = Settings::defaults(&models, 5, Require::default(), Backend::Auto);
    let out = std::env::temp_dir().join(format!("graspforge-bench-library-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let entries = bulk::entries(&folder, Units::M, 1.0)?;
    let start = Instant::now();
    let summary = bulk::run(&entries, &out, &settings, false, true, true)?;
    let seconds = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&out);
    Ok(RenderReport {
        mesh: graspforge::eval::throughput::display_name(&mesh_path),
        triangles: m.triangles.len(),
        adapter: t.adapter(),
        size: 256,
        thumbnails: hands.len(),
        ms_per_thumbnail: ms,
        library_folder: folder.display().to_string(),
        library_objects: summary.objects,
        library_grasps: summary.grasps,
        library_seconds: seconds,
        library_grasps_per_s: summary.grasps as f64 / seconds,
        program_version: graspforge::PROGRAM_VERSION,
    })
}

pub fn print(r: &RenderReport) {
    println!(
        "thumbnails {}x{} on {} ({} triangles), {}: {:.2} ms each after warm-up",
        r.size, r.size, r.mesh, r.triangles, r.adapter, r.ms_per_thumbnail
    );
    println!(
        "library over {}: {} objects, {} grasps in {:.2} s = {:.1} grasps/s (scenes and thumbnails included)",
        r.library_folder, r.library_objects, r.library_grasps, r.library_seconds, r.library_grasps_per_s
    );
}

fn main() -> anyhow::Result<()> {
    let args = common::BenchArgs::parse("runs", 50, "target/bench/render.json")?;
    let report = run(&args.shared, args.count)?;
    print(&report);
    args.write(&report)
}
