//! `graspforge inspect`: a mesh's size, bounds, area and topology, and what loading
//! cleaned up.

use std::process::ExitCode;

use clap::Args;

use super::args::MeshArgs;
use graspforge::mesh::{self, validate::topology};

#[derive(Args)]
pub struct InspectArgs {
    #[command(flatten)]
    mesh: MeshArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct Bounds {
    min: [f32; 3],
    max: [f32; 3],
}

#[derive(serde::Serialize)]
struct Inspection {
    path: String,
    format: &'static str,
    units: mesh::Units,
    scale: f64,
    triangles: usize,
    vertices: usize,
    bounds: Bounds,
    size: [f32; 3],
    area: f64,
    watertight: bool,
    boundary_edges: usize,
    non_manifold_edges: usize,
    degenerate_removed: usize,
    duplicate_vertices_merged: usize,
    load_seconds: f64,
    warnings: Vec<String>,
}

pub fn run(args: InspectArgs) -> anyhow::Result<ExitCode> {
    let (m, report) = args.mesh.load()?;
    let topo = topology(&m);
    let (lo, hi) = m.bounds().expect("a loaded mesh has vertices");
    let out = Inspection {
        path: args.mesh.name(),
        format: report.format,
        units: args.mesh.units,
        scale: args.mesh.scale,
        triangles: m.triangles.len(),
        vertices: m.positions.len(),
        bounds: Bounds {
            min: lo.to_array(),
            max: hi.to_array(),
        },
        size: (hi - lo).to_array(),
        area: m.area(),
        watertight: topo.watertight(),
        boundary_edges: topo.boundary_edges,
        non_manifold_edges: topo.non_manifold_edges,
        degenerate_removed: report.degenerate_removed,
        duplicate_vertices_merged: report.duplicate_vertices_merged,
        load_seconds: report.load_seconds,
        warnings: report.warnings.clone(),
    };
    if args.json {
        println!("{}", serde_json::to_string(&out)?);
        return Ok(ExitCode::SUCCESS);
    }
    let v = |a: [f32; 3]| format!("[{:.4}, {:.4}, {:.4}]", a[0], a[1], a[2]);
    println!("{} ({})", out.path, out.format);
    println!(
        "  triangles    {} ({} degenerate removed)",
        out.triangles, out.degenerate_removed
    );
    println!(
        "  vertices     {} ({} duplicates merged)",
        out.vertices, out.duplicate_vertices_merged
    );
    println!("  bounds (m)   min {} max {}", v(out.bounds.min), v(out.bounds.max));
    println!("  size (m)     {}", v(out.size));
    println!("  area (m^2)   {:.6}", out.area);
    println!(
        "  watertight   {} ({} boundary edges, {} non-manifold)",
        if out.watertight { "yes" } else { "no" },
        out.boundary_edges,
        out.non_manifold_edges
    );
    println!("  load time    {:.3} s", out.load_seconds);
    Ok(ExitCode::SUCCESS)
}
