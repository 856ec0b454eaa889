//! `cargo bench --bench ceiling [-- --runs N --out FILE --shared DIR]`
//!
//! What the GPU can reach at best on this adapter, against the CPU on the same work.
//! Each query point (3 mm off a triangle of dragon_150000, in the BVH's order, so that
//! neighbouring invocations read neighbouring triangles) takes the least distance to a
//! list of 8, 32 or 128 nearby triangles: no traversal, no stack, every list the same
//! length, nothing for lanes to diverge on but the distance routine itself. That is
//! the friendliest kernel an exact distance query can be; the evaluator's real queries
//! (bench/evaluator.rs) add the search. Two routines, each on both paths: the
//! evaluator's exact one (Ericson's seven regions) and a branchless one (the plane and
//! all three edges, as SIMD prefers). Every GPU figure is checked against the CPU's.
//! Prints triangle tests per second and writes JSON (default
//! `target/bench/ceiling.json`).

mod common;

use std::time::Instant;

use glam::{Vec3, Vec3A};
use graspforge::gpu::GpuContext;
use graspforge::gpu::structs::GpuTriangle;
use graspforge::mesh::triangle::closest_on_triangle;
use graspforge::mesh::{self, Surface};
use rayon::prelude::*;
use wgpu::util::DeviceExt;

const MESH: &str = "meshes/stanford/dragon_150000.ply";
const QUERIES: usize = 1 << 17;
const LIST_LENGTHS: [usize; 3] = [8, 32, 128];
const WORKGROUP: usize = 64;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    queries: u32,
    list_len: u32,
    branchless: u32,
    _pad: u32,
}

/// Twin of `branchless_d2` in bench/ceiling.wgsl.
fn branchless_d2(p: Vec3A, a: Vec3A, b: Vec3A, c: Vec3A) -> f32 {
    let segment = |a: Vec3A, ab: Vec3A| {
        let t = ((p - a).dot(ab) / ab.dot(ab).max(1e-30)).clamp(0.0, 1.0);
        (a + t * ab - p).length_squared()
    };
    let n = (b - a).cross(c - a);
    let inside =
        (b - a).cross(p - a).dot(n) >= 0.0 && (c - b).cross(p - b).dot(n) >= 0.0 && (a - c).cross(p - c).dot(n) >= 0.0;
    if inside {
        let h = (p - a).dot(n);
        h * h / n.dot(n).max(1e-30)
    } else {
        segment(a, b - a).min(segment(b, c - b)).min(segment(c, a - c))
    }
}

fn exact_d2(p: Vec3A, a: Vec3A, b: Vec3A, c: Vec3A) -> f32 {
    (closest_on_triangle(p, a, b, c).0 - p).length_squared()
}

fn median(mut t: Vec<f64>) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

struct Gpu {
    ctx: GpuContext,
    pipeline: wgpu::ComputePipeline,
    triangles: wgpu::Buffer,
    queries: wgpu::Buffer,
}

impl Gpu {
    fn new(triangles: &[[Vec3; 3]], queries: &[Vec3]) -> anyhow::Result<Gpu> {
        let ctx = GpuContext::new()?;
        let text = graspforge::gpu::shaders::resolve("ceiling", include_str!("ceiling.wgsl"))?;
        let device = &ctx.device;
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("ceiling"),
            source: wgpu::ShaderSource::Wgsl(text.into()),
        });
        let pipeline = ctx.checked(|| ctx.compute_pipeline("ceiling", &module))?;
        let storage = |label, contents: &[u8]| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        let tris: Vec<GpuTriangle> = triangles.iter().map(|&t| GpuTriangle::new(t)).collect();
        let q4: Vec<[f32; 4]> = queries.iter().map(|q| q.extend(0.0).to_array()).collect();
        let triangles = storage("triangles", bytemuck::cast_slice(&tris));
        let queries = storage("queries", bytemuck::cast_slice(&q4));
        Ok(Gpu {
            ctx,
            pipeline,
            triangles,
            queries,
        })
    }

    /// The least squared distances, and the seconds of each of `runs` timed
    /// submissions (after one untimed).
    fn run(&self, lists: &[u32], len: usize, branchless: bool, runs: usize) -> anyhow::Result<(Vec<f32>, Vec<f64>)> {
        let device = &self.ctx.device;
        let n = lists.len() / len;
        let params = Params {
            queries: n as u32,
            list_len: len as u32,
            branchless: branchless as u32,
            _pad: 0,
        };
        let init = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let params = init("params", bytemuck::bytes_of(&params), wgpu::BufferUsages::UNIFORM);
        let lists = init("lists", bytemuck::cast_slice(lists), wgpu::BufferUsages::STORAGE);
        let size = (n * 4) as u64;
        let out = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("out"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let staging = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("staging"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("ceiling"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[&params, &self.queries, &self.triangles, &lists, &out]
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect::<Vec<_>>(),
        });
        let mut seconds = Vec::new();
        let mut values = Vec::new();
        for run in 0..=runs {
            let t = Instant::now();
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let mut pass = encoder.begin_compute_pass(&Default::default());
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &bind, &[]);
                pass.dispatch_workgroups(n.div_ceil(WORKGROUP) as u32, 1, 1);
            }
            encoder.copy_buffer_to_buffer(&out, 0, &staging, 0, size);
            self.ctx.queue.submit([encoder.finish()]);
            let bytes = self.ctx.map_read(&staging, size)?;
            if run > 0 {
                seconds.push(t.elapsed().as_secs_f64());
            }
            values = bytemuck::pod_collect_to_vec(&bytes);
        }
        Ok((values, seconds))
    }
}

fn main() -> anyhow::Result<()> {
    let args = common::BenchArgs::parse("runs", 3, "target/bench/ceiling.json")?;
    let path = args.shared.join(MESH);
    let surface = Surface::new(mesh::load(&path, &Default::default())?.0);
    // Triangles in the BVH's order: neighbours in the array are neighbours in space.
    let order = &surface.bvh.triangles;
    let triangles: Vec<[Vec3; 3]> = order.iter().map(|&t| surface.mesh.corners(t as usize)).collect();
    let nt = triangles.len();
    let slot_of = |i: usize| i * nt / QUERIES;
    let queries: Vec<Vec3> = (0..QUERIES)
        .map(|i| {
            let s = slot_of(i);
            let [a, b, c] = triangles[s];
            (a + b + c) / 3.0 + 0.003 * surface.face_normals[order[s] as usize]
        })
        .collect();
    let gpu = Gpu::new(&triangles, &queries)?;
    let adapter = format!("{} ({:?})", gpu.ctx.info.name, gpu.ctx.info.backend);
    println!(
        "the friendliest exact kernel, triangle tests per second, {QUERIES} queries on {} ({nt} triangles): GPU {adapter} vs CPU ({} threads)",
        path.file_name().unwrap_or_default().to_string_lossy(),
        rayon::current_num_threads()
    );
    let mut report = Vec::new();
    for len in LIST_LENGTHS {
        // Each query's list: the `len` slots around its own.
        let lists: Vec<u32> = (0..QUERIES)
            .flat_map(|i| {
                let first = slot_of(i).saturating_sub(len / 2).min(nt - len);
                (first..first + len).map(|s| s as u32)
            })
            .collect();
        let tests = (QUERIES * len) as f64;
        let (mut cpu_best, mut gpu_best) = (0f64, 0f64);
        let mut line = format!("  list {len:>4}:");
        for (name, f, branchless) in [
            ("exact", exact_d2 as fn(Vec3A, Vec3A, Vec3A, Vec3A) -> f32, false),
            ("branchless", branchless_d2, true),
        ] {
            let cpu_run = || -> Vec<f32> {
                queries
                    .par_iter()
                    .zip(lists.par_chunks(len))
                    .map(|(&q, list)| {
                        let q = Vec3A::from(q);
                        list.iter().fold(f32::MAX, |best, &s| {
                            let [a, b, c] = triangles[s as usize].map(Vec3A::from);
                            best.min(f(q, a, b, c))
                        })
                    })
                    .collect()
            };
            let reference = cpu_run();
            let cpu_s = median(
                (0..args.count)
                    .map(|_| {
                        let t = Instant::now();
                        std::hint::black_box(cpu_run());
                        t.elapsed().as_secs_f64()
                    })
                    .collect(),
            );
            let (values, seconds) = gpu.run(&lists, len, branchless, args.count)?;
            let gpu_s = median(seconds);
            let worst = values
                .iter()
                .zip(&reference)
                .map(|(g, c)| (g.sqrt() - c.sqrt()).abs())
                .fold(0f32, f32::max);
            anyhow::ensure!(worst <= 1e-6, "{name}, list {len}: the GPU is {worst} m off the CPU");
            let (cpu_rate, gpu_rate) = (tests / cpu_s / 1e6, tests / gpu_s / 1e6);
            cpu_best = cpu_best.max(cpu_rate);
            gpu_best = gpu_best.max(gpu_rate);
            line += &format!(
                "  {name}: GPU {gpu_rate:6.1} M/s CPU {cpu_rate:6.1} M/s ({:.2})",
                gpu_rate / cpu_rate
            );
            report.push(serde_json::json!({
                "list": len, "routine": name, "gpu_tests_per_s": tests / gpu_s,
                "cpu_tests_per_s": tests / cpu_s, "gpu_over_cpu": cpu_s / gpu_s, "worst_m": worst,
            }));
            if branchless {
                line += &format!("  best GPU over best CPU {:.2}", gpu_best / cpu_best);
            }
        }
        println!("{line}");
    }
    args.write(&serde_json::json!({"adapter": adapter, "queries": QUERIES, "triangles": nt, "figures": report}))
}
