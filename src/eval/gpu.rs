//! The GPU evaluator: the host side of shaders/kinematics.wgsl, sensors.wgsl,
//! score_sensors.wgsl, collide.wgsl and score.wgsl. The mesh (BVH nodes, triangle
//! corners and feature normals in leaf order, winding-number nodes), the hand and the
//! grasp space are uploaded once; batch buffers are sized once for the largest batch
//! the limits allow and reused; per batch one submission: the candidates go up (each
//! with its bound: see [`Batch::bounds`]), the five kernels run, and the records (and
//! the readings, when asked for) are copied into one persistent staging buffer,
//! mapped once. Candidates whose traversal ran out of stack
//! or iteration budget are re-evaluated exactly on the CPU and counted.

use std::time::Instant;

use glam::Vec3;
use wgpu::util::DeviceExt;

use super::batch::{Batch, EvalError, EvalStats, Evaluated, Evaluator, Intrinsics, Scene, check_batch};
use super::cpu::CpuEvaluator;
use crate::gpu::structs::{
    CollisionOut, EvalParams, FLAG_BUDGET, FLAG_FOUND, FLAG_STACK_OVERFLOW, GpuHand, GpuRecord, GpuTriangle,
    GpuWindingNode, MAX_COMPONENTS, MAX_PAIRS, MAX_SENSORS, PRIMITIVES, SensorOut, SlotFeatures,
};
use crate::gpu::{GpuContext, GpuError, bindings};
use crate::hand::{Group, Hand, POSTURE_LEN};
use crate::metric::{CollisionReading, Metric, MetricConfig, SensorReading};
use crate::space::pca::MAX_DIMS;

const WORKGROUP: u32 = 64;
/// Workgroups per row of a 2-D dispatch: every kernel uses the same row stride.
const ROW_GROUPS: u32 = 256;
/// The most candidates one submission carries.
pub const MAX_BATCH: usize = 65_536;

struct Kernel {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
}

/// The evaluator's kernels, one per shader (see the module docs).
struct Kernels {
    kinematics: Kernel,
    sensors: Kernel,
    score_sensors: Kernel,
    collide: Kernel,
    score: Kernel,
}

impl Kernels {
    /// The kernels in the order one submission runs them, each with its invocations
    /// for `n` candidates of `s` sensors: one per candidate, per sensor, per
    /// candidate, per collision primitive, per candidate.
    fn in_order(&self, n: usize, s: usize) -> [(&Kernel, usize); 5] {
        [
            (&self.kinematics, n),
            (&self.sensors, n * s),
            (&self.score_sensors, n),
            (&self.collide, n * PRIMITIVES),
            (&self.score, n),
        ]
    }
}

pub struct GpuEvaluator<'a> {
    ctx: GpuContext,
    scene: Scene<'a>,
    cpu: CpuEvaluator<'a>,
    capacity: usize,
    sensors_per: usize,
    params: wgpu::Buffer,
    candidates: wgpu::Buffer,
    centres: wgpu::Buffer,
    readings: wgpu::Buffer,
    records: wgpu::Buffer,
    /// Where a submission copies what comes back (records, then the readings, centres
    /// and collision readings when asked for), mapped once per submission.
    staging: wgpu::Buffer,
    kernels: Kernels,
    collisions: wgpu::Buffer,
    stats: EvalStats,
}

fn storage(device: &wgpu::Device, label: &str, bytes: &[u8]) -> wgpu::Buffer {
    // An empty binding is not allowed: pad to 16 bytes.
    let mut data = bytes.to_vec();
    data.resize(data.len().max(16), 0);
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: &data,
        usage: wgpu::BufferUsages::STORAGE,
    })
}

fn v4(v: Vec3, w: f32) -> [f32; 4] {
    v.extend(w).to_array()
}

/// The hand as the kernels read it.
fn gpu_hand(hand: &Hand) -> Result<GpuHand, EvalError> {
    if hand.sensors.len() > MAX_SENSORS || hand.pairs.len() > MAX_PAIRS {
        return Err(EvalError::Unsupported(format!(
            "the GPU evaluator takes up to {MAX_SENSORS} sensors and {MAX_PAIRS} pairs; hand {} has {} and {} (use --backend cpu)",
            hand.id,
            hand.sensors.len(),
            hand.pairs.len()
        )));
    }
    let mut g: GpuHand = bytemuck::Zeroable::zeroed();
    for (j, joint) in hand.joints.iter().enumerate() {
        g.joint_rest[j] = v4(joint.rest, 0.0);
        let a = &joint.axes;
        g.axes[3 * j] = v4(a.flexion, 0.0);
        g.axes[3 * j + 1] = v4(a.abduction, 0.0);
        g.axes[3 * j + 2] = v4(a.twist, 0.0);
        let r = &joint.range;
        g.ranges[2 * j] = [r.flexion[0], r.flexion[1], r.abduction[0], r.abduction[1]].map(f32::to_radians);
        g.ranges[2 * j + 1] = [r.twist[0].to_radians(), r.twist[1].to_radians(), 0.0, 0.0];
    }
    for (d, t) in hand.tips.iter().enumerate() {
        g.tips[d] = v4(*t, 0.0);
    }
    for (i, s) in hand.sensors.iter().enumerate() {
        g.sensor_rest[i] = v4(s.rest, s.radius);
        let group = match s.group {
            Group::Thumb => 0,
            Group::Fingers => 1,
            Group::Palm => 2,
        };
        g.sensor_info[i] = [s.joint.map_or(0, |j| j as u32 + 1), group, 0, 0];
    }
    for (k, p) in hand.pairs.iter().enumerate() {
        let e = &mut g.pairs[k / 2];
        e[2 * (k % 2)] = p.sensors[0] as u32;
        e[2 * (k % 2) + 1] = p.sensors[1] as u32;
    }
    let c = &hand.collision;
    let radii: Vec<(f32, usize)> = c
        .capsules
        .iter()
        .map(|c| (c.radius, c.anchor))
        .chain(std::iter::once((c.palm.radius, c.palm.anchor)))
        .collect();
    for (k, (radius, anchor)) in radii.into_iter().enumerate() {
        g.primitive_radius[k / 4][k % 4] = radius;
        g.primitive_anchor[k / 4][k % 4] = anchor as u32;
    }
    for (k, corner) in c.palm.corners.iter().enumerate() {
        g.palm[k] = v4(*corner, 0.0);
    }
    Ok(g)
}

/// The mesh as the kernels read it, in BVH leaf order: each slot's corners, its
/// features' normals, and the winding-number tree; `Unsupported` when one of them
/// is larger than a storage binding may be (`binding` bytes).
fn mesh_buffers(surface: &crate::mesh::Surface, binding: u64) -> Result<MeshBuffers, EvalError> {
    let corners: Vec<GpuTriangle> = surface.slot_corners.iter().map(|&c| GpuTriangle::new(c)).collect();
    let features: Vec<SlotFeatures> = surface
        .bvh
        .triangles
        .iter()
        .map(|&t| {
            let t = t as usize;
            let tri = surface.mesh.triangles[t];
            SlotFeatures {
                face: surface.face_normals[t].to_array(),
                open: surface.open_features[t] as u32,
                edges: surface.edge_normals[t].map(|n| v4(n, 0.0)),
                vertices: tri.map(|v| v4(surface.vertex_normals[v as usize], 0.0)),
            }
        })
        .collect();
    let winding: Vec<GpuWindingNode> = surface
        .winding
        .iter()
        .map(|w| GpuWindingNode {
            center_radius: v4(w.center.as_vec3(), w.radius as f32),
            dipole: v4(w.dipole.as_vec3(), 0.0),
            quadrupole: [w.quadrupole.x_axis, w.quadrupole.y_axis, w.quadrupole.z_axis].map(|c| v4(c.as_vec3(), 0.0)),
        })
        .collect();
    let largest = [
        std::mem::size_of_val(&corners[..]),
        std::mem::size_of_val(&features[..]),
        std::mem::size_of_val(&winding[..]),
    ]
    .into_iter()
    .max()
    .unwrap_or(0) as u64;
    if largest > binding {
        return Err(EvalError::Unsupported(format!(
            "the mesh needs a {largest}-byte storage binding, the adapter allows {binding}: simplify the mesh or use --backend cpu"
        )));
    }
    Ok(MeshBuffers {
        corners,
        features,
        winding,
    })
}

/// See [`mesh_buffers`].
struct MeshBuffers {
    corners: Vec<GpuTriangle>,
    features: Vec<SlotFeatures>,
    winding: Vec<GpuWindingNode>,
}

/// The grasp space as the kernels read it: PCA mean, components, then the packed
/// mixture (empty without one).
fn model_data(space: Option<&crate::space::GraspSpace>) -> Result<Vec<f32>, EvalError> {
    let mut model: Vec<f32> = Vec::new();
    if let Some(space) = space {
        if space.gmm.k() > MAX_COMPONENTS {
            return Err(EvalError::Unsupported(format!(
                "the GPU evaluator takes mixtures of up to {MAX_COMPONENTS} components; model \"{}\" has {} (use --backend cpu)",
                space.label,
                space.gmm.k()
            )));
        }
        model.extend(space.pca.mean.iter().map(|&v| v as f32));
        for c in &space.pca.components {
            model.extend(c.iter().map(|&v| v as f32));
        }
        model.extend(space.gmm.packed());
    }
    Ok(model)
}

/// A kernel: its pipeline and its bind group of `buffers` (by binding name);
/// `Unsupported` when it binds more storage buffers than the adapter allows.
fn kernel(ctx: &GpuContext, layout: &bindings::Layout, buffers: &[(&str, &wgpu::Buffer)]) -> Result<Kernel, EvalError> {
    let device = &ctx.device;
    let name = layout.shader;
    let (wanted, allowed) = (
        layout.storage_buffers(),
        ctx.limits.max_storage_buffers_per_shader_stage,
    );
    if wanted > allowed {
        return Err(EvalError::Unsupported(format!(
            "the {name} kernel binds {wanted} storage buffers, the adapter allows {allowed} (use --backend cpu)"
        )));
    }
    let entries = layout.entries(buffers).map_err(GpuError::Validation)?;
    let module = crate::gpu::shaders::trusted_module(device, name).map_err(|e| GpuError::Validation(e.to_string()))?;
    ctx.checked(|| {
        let pipeline = ctx.compute_pipeline(name, &module);
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(name),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &entries,
        });
        Kernel { pipeline, bind }
    })
    .map_err(EvalError::from)
}

/// The buffers of a batch, sized once for the most candidates one submission
/// carries on this device (readings are the largest binding per candidate, and the
/// staging buffer takes everything that comes back).
struct BatchBuffers {
    capacity: usize,
    params: wgpu::Buffer,
    candidates: wgpu::Buffer,
    centres: wgpu::Buffer,
    posture_terms: wgpu::Buffer,
    readings: wgpu::Buffer,
    cores: wgpu::Buffer,
    collisions: wgpu::Buffer,
    records: wgpu::Buffer,
    staging: wgpu::Buffer,
}

/// See [`BatchBuffers`]: for candidates of `s` sensors.
fn batch_buffers(ctx: &GpuContext, s: usize) -> BatchBuffers {
    let device = &ctx.device;
    let binding = ctx.limits.max_storage_buffer_binding_size;
    let per_candidate = (s * std::mem::size_of::<SensorOut>()) as u64;
    let staged_per_candidate = (std::mem::size_of::<GpuRecord>()
        + s * (std::mem::size_of::<SensorOut>() + 16)
        + PRIMITIVES * std::mem::size_of::<CollisionOut>()) as u64;
    let capacity = (binding / per_candidate.max(1))
        .min(ctx.limits.max_buffer_size / staged_per_candidate)
        .min(MAX_BATCH as u64)
        .max(1) as usize;
    let stride = (POSTURE_LEN + 7) as u64;
    let buf = |label: &str, size: u64, usage: wgpu::BufferUsages| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: size.max(16),
            usage,
            mapped_at_creation: false,
        })
    };
    let rw = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
    let params = buf(
        "params",
        std::mem::size_of::<EvalParams>() as u64,
        wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    );
    let candidates = buf("candidates", capacity as u64 * stride * 4, rw);
    let centres = buf("centres", (capacity * s * 16) as u64, rw);
    let posture_terms = buf("posture terms", capacity as u64 * 16, rw);
    let readings = buf("readings", capacity as u64 * per_candidate, rw);
    let cores = buf("cores", (capacity * PRIMITIVES * 64) as u64, rw);
    let collisions = buf(
        "collisions",
        (capacity * PRIMITIVES * std::mem::size_of::<CollisionOut>()) as u64,
        rw,
    );
    let records = buf("records", (capacity * std::mem::size_of::<GpuRecord>()) as u64, rw);
    let staging = buf(
        "staging",
        capacity as u64 * staged_per_candidate,
        wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
    );
    BatchBuffers {
        capacity,
        params,
        candidates,
        centres,
        posture_terms,
        readings,
        cores,
        collisions,
        records,
        staging,
    }
}

impl<'a> GpuEvaluator<'a> {
    /// Uploads the scene to the process's GPU ([`GpuContext::shared`]).
    pub fn new(scene: Scene<'a>) -> Result<GpuEvaluator<'a>, EvalError> {
        GpuEvaluator::with_context(GpuContext::shared()?, scene)
    }

    pub fn with_context(ctx: GpuContext, scene: Scene<'a>) -> Result<GpuEvaluator<'a>, EvalError> {
        let t = Instant::now();
        let device = &ctx.device;
        let hand = gpu_hand(scene.hand)?;
        let surface = scene.surface;
        let s = scene.hand.sensors.len();
        let binding = ctx.limits.max_storage_buffer_binding_size;
        let mesh = mesh_buffers(surface, binding)?;
        let model = model_data(scene.space)?;
        let BatchBuffers {
            capacity,
            params,
            candidates,
            centres,
            posture_terms,
            readings,
            cores,
            collisions,
            records,
            staging,
        } = batch_buffers(&ctx, s);
        let hand_buf = storage(device, "hand", bytemuck::bytes_of(&hand));
        let model_buf = storage(device, "model", bytemuck::cast_slice(&model));
        let nodes_buf = storage(device, "bvh nodes", bytemuck::cast_slice(&surface.bvh.nodes));
        let corners_buf = storage(device, "corners", bytemuck::cast_slice(&mesh.corners));
        let features_buf = storage(device, "features", bytemuck::cast_slice(&mesh.features));
        let winding_buf = storage(device, "winding", bytemuck::cast_slice(&mesh.winding));
        let kernel = |layout: &bindings::Layout, buffers: &[(&str, &wgpu::Buffer)]| kernel(&ctx, layout, buffers);
        // The sensor and collision queries share their first bindings (shaders/shared/mesh.wgsl).
        let mesh_queries = [
            ("params", &params),
            ("nodes", &nodes_buf),
            ("corners", &corners_buf),
            ("features", &features_buf),
            ("winding", &winding_buf),
            ("centres", &centres),
            ("readings", &readings),
        ];
        let kernels = Kernels {
            kinematics: kernel(
                &bindings::KINEMATICS,
                &[
                    ("params", &params),
                    ("hand", &hand_buf),
                    ("model", &model_buf),
                    ("candidates", &candidates),
                    ("centres", &centres),
                    ("posture_terms", &posture_terms),
                    ("cores", &cores),
                ],
            )?,
            sensors: kernel(&bindings::SENSORS, &mesh_queries)?,
            score_sensors: kernel(
                &bindings::SCORE_SENSORS,
                &[
                    ("params", &params),
                    ("hand", &hand_buf),
                    ("centres", &centres),
                    ("readings", &readings),
                    ("posture_terms", &posture_terms),
                    ("records", &records),
                ],
            )?,
            collide: kernel(
                &bindings::COLLIDE,
                &[
                    &mesh_queries[..],
                    &[
                        ("hand", &hand_buf),
                        ("cores", &cores),
                        ("candidates", &candidates),
                        ("records", &records),
                        ("collisions", &collisions),
                    ],
                ]
                .concat(),
            )?,
            score: kernel(
                &bindings::SCORE,
                &[
                    ("params", &params),
                    ("hand", &hand_buf),
                    ("collisions", &collisions),
                    ("records", &records),
                ],
            )?,
        };
        ctx.wait()?;
        let stats = EvalStats {
            upload_s: t.elapsed().as_secs_f64(),
            ..Default::default()
        };
        Ok(GpuEvaluator {
            scene,
            cpu: CpuEvaluator::new(scene),
            capacity,
            sensors_per: s,
            params,
            candidates,
            centres,
            readings,
            records,
            staging,
            collisions,
            kernels,
            stats,
            ctx,
        })
    }

    /// The most candidates one submission carries on this device.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    pub fn adapter(&self) -> String {
        format!("{} ({:?})", self.ctx.info.name, self.ctx.info.backend)
    }

    fn params(&self, n: usize, dims: usize, stride: usize) -> EvalParams {
        let c = &self.scene.config;
        let space = self.scene.space;
        EvalParams {
            candidates: n as u32,
            sensors: self.sensors_per as u32,
            pairs: self.scene.hand.pairs.len() as u32,
            dims: dims as u32,
            components: space.map_or(0, |s| s.gmm.k() as u32),
            stride: stride as u32,
            row_stride: ROW_GROUPS * WORKGROUP,
            has_model: space.is_some() as u32,
            penetration_penalty: c.penetration_penalty,
            distance_unit_m: c.distance_unit_m,
            contact_tolerance_m: c.contact_tolerance_m,
            cone_angle: c.cone_angle(),
            infeasible_penalty: c.infeasible_penalty,
            joint_limit_weight: c.joint_limit_weight,
            log_tau: space.map_or(0.0, |s| s.log_tau as f32),
            penetration_margin_m: c.penetration_margin_m,
            penetration_allowance_m: c.penetration_allowance_m,
            depth_weight: c.depth_weight,
            primitives: PRIMITIVES as u32,
            feasibility_slope: c.feasibility_slope,
        }
    }

    /// One submission of at most `capacity` candidates.
    /// Candidates `start..start + n` of `batch` as the kinematics kernel reads them
    /// (per candidate: the intrinsics, the wrist's rotation and translation, the
    /// bound), with the intrinsics' dimensions (0: postures) and the stride.
    fn candidate_data(&self, batch: &Batch, start: usize, n: usize, want_sensors: bool) -> (usize, usize, Vec<f32>) {
        let (dims, intr): (usize, Box<dyn Fn(usize, &mut Vec<f32>)>) = match batch.intrinsics {
            Intrinsics::Postures(p) => (0, Box::new(move |i, out: &mut Vec<f32>| out.extend_from_slice(&p[i]))),
            Intrinsics::Coords(c) => {
                let d = self.scene.space.expect("checked").dims();
                (
                    d,
                    Box::new(move |i, out: &mut Vec<f32>| out.extend_from_slice(&c[i * d..(i + 1) * d])),
                )
            }
        };
        let stride = if dims == 0 { POSTURE_LEN } else { dims } + 7;
        debug_assert!(dims <= MAX_DIMS);
        // As the CPU's: a bound only where the values alone are asked for.
        // f32::MAX where there is none (collide.wgsl skips nothing at or above 3e38:
        // WGSL may assume that no value is infinite or NaN).
        let bound = |i: usize| {
            let b = batch.bound(i, want_sensors);
            if b < 3.0e38 { b } else { f32::MAX }
        };
        let mut data = Vec::with_capacity(n * stride);
        for i in start..start + n {
            intr(i, &mut data);
            let w = &batch.wrists[i];
            data.extend_from_slice(&w.rotation.to_array());
            data.extend_from_slice(&w.translation.to_array());
            data.push(bound(i));
        }
        (dims, stride, data)
    }

    fn run(&mut self, batch: &Batch, start: usize, n: usize, want_sensors: bool) -> Result<Evaluated, EvalError> {
        let t = Instant::now();
        let (dims, stride, data) = self.candidate_data(batch, start, n, want_sensors);
        let q = &self.ctx.queue;
        q.write_buffer(&self.params, 0, bytemuck::bytes_of(&self.params(n, dims, stride)));
        q.write_buffer(&self.candidates, 0, bytemuck::cast_slice(&data));
        self.stats.upload_s += t.elapsed().as_secs_f64();

        let t = Instant::now();
        let s = self.sensors_per;
        let device = &self.ctx.device;
        let kernels = &self.kernels;
        // What comes back, in order: the records, then (asked for) the readings, the
        // sensor centres and the collision readings.
        let record_bytes = (n * std::mem::size_of::<GpuRecord>()) as u64;
        let mut parts = vec![(&self.records, record_bytes)];
        if want_sensors {
            parts.push((&self.readings, (n * s * std::mem::size_of::<SensorOut>()) as u64));
            parts.push((&self.centres, (n * s * 16) as u64));
            parts.push((
                &self.collisions,
                (n * PRIMITIVES * std::mem::size_of::<CollisionOut>()) as u64,
            ));
        }
        let staging = &self.staging;
        // One submission: the five kernels and the copies back.
        self.ctx.checked(|| {
            let mut encoder = device.create_command_encoder(&Default::default());
            for (k, invocations) in kernels.in_order(n, s) {
                let groups = (invocations as u32).div_ceil(WORKGROUP);
                let mut pass = encoder.begin_compute_pass(&Default::default());
                pass.set_pipeline(&k.pipeline);
                pass.set_bind_group(0, &k.bind, &[]);
                pass.dispatch_workgroups(groups.min(ROW_GROUPS), groups.div_ceil(ROW_GROUPS), 1);
            }
            let mut at = 0;
            for &(buffer, size) in &parts {
                encoder.copy_buffer_to_buffer(buffer, 0, staging, at, size);
                at += size;
            }
            q.submit([encoder.finish()]);
        })?;
        let total: u64 = parts.iter().map(|p| p.1).sum();
        let bytes = self.ctx.map_read(staging, total)?;
        self.stats.dispatch_s += t.elapsed().as_secs_f64();

        let t = Instant::now();
        // Copied out of the bytes rather than cast in place: a byte vector's alignment
        // is not promised.
        let records: Vec<GpuRecord> = bytemuck::pod_collect_to_vec(&bytes[..record_bytes as usize]);
        let mut metrics: Vec<Metric> = records
            .iter()
            .map(|r| metric_of(r, self.scene.space.is_some() && dims > 0))
            .collect();
        let config = self.scene.config;
        let (mut readings, mut collisions) = (Vec::new(), Vec::new());
        if want_sensors {
            let (mut at, mut next) = (record_bytes as usize, 1);
            let mut part = || {
                let size = parts[next].1 as usize;
                let slice = &bytes[at..at + size];
                at += size;
                next += 1;
                slice
            };
            let out: Vec<SensorOut> = bytemuck::pod_collect_to_vec(part());
            let centres: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(part());
            readings = out
                .iter()
                .zip(&centres)
                .map(|(o, c)| reading_of(o, c, &config))
                .collect();
            let out: Vec<CollisionOut> = bytemuck::pod_collect_to_vec(part());
            let radii = primitive_radii(self.scene.hand);
            collisions = out
                .iter()
                .enumerate()
                .map(|(i, o)| collision_of(o, radii[i % PRIMITIVES], &config))
                .collect();
        }
        self.stats.readback_s += t.elapsed().as_secs_f64();
        // Traversals that ran out of stack or budget: exact answers from the CPU.
        for (i, r) in records.iter().enumerate() {
            if r.flags & (FLAG_STACK_OVERFLOW | FLAG_BUDGET) != 0 {
                let e = self.cpu.one(batch, start + i);
                metrics[i] = e.metric;
                if want_sensors {
                    readings[i * s..(i + 1) * s].copy_from_slice(&e.sensors);
                    collisions[i * PRIMITIVES..(i + 1) * PRIMITIVES].copy_from_slice(&e.collisions);
                }
                self.stats.cpu_rechecked += 1;
            }
        }
        self.stats.submissions += 1;
        self.stats.candidates += n as u64;
        Ok(Evaluated {
            metrics,
            sensors: want_sensors.then_some(readings),
            collisions: want_sensors.then_some(collisions),
        })
    }
}

/// Each collision primitive's radius: the 15 capsules, then the palm.
fn primitive_radii(hand: &Hand) -> Vec<f32> {
    let c = &hand.collision;
    c.capsules.iter().map(|c| c.radius).chain([c.palm.radius]).collect()
}

fn metric_of(r: &GpuRecord, density: bool) -> Metric {
    Metric {
        total: r.total,
        distance: r.distance,
        angle: r.angle,
        penetration: r.penetration,
        depth: r.depth,
        penetrating: r.penetrating,
        max_penetration_m: r.max_penetration_m,
        colliding: r.colliding,
        hand_penetration_m: r.hand_penetration_m,
        contacts: r.contacts,
        contact_groups: r.contact_groups,
        pairs_in_cone: r.pairs_in_cone,
        stable_pairs: r.stable_pairs,
        joint_limit: r.joint_limit,
        joints_out_of_range: r.joints_out_of_range,
        feasibility: r.feasibility,
        log_density: density.then_some(r.log_density),
    }
}

fn reading_of(o: &SensorOut, centre: &[f32; 4], config: &MetricConfig) -> SensorReading {
    SensorReading::new(
        Vec3::new(centre[0], centre[1], centre[2]),
        centre[3],
        o.closest[3],
        Vec3::new(o.closest[0], o.closest[1], o.closest[2]),
        Vec3::from_array(o.normal),
        config,
    )
}

fn collision_of(o: &CollisionOut, radius: f32, config: &MetricConfig) -> CollisionReading {
    let found = o.flags & FLAG_FOUND != 0;
    let (on_core, on_mesh) = if found {
        (Vec3::from_array(o.on_core), Vec3::from_array(o.on_mesh))
    } else {
        (Vec3::ZERO, Vec3::ZERO)
    };
    CollisionReading::new(radius, found, o.signed_distance, on_core, on_mesh, config)
}

impl Evaluator for GpuEvaluator<'_> {
    fn backend(&self) -> crate::eval::Backend {
        crate::eval::Backend::Gpu
    }

    fn describe(&self) -> String {
        format!("gpu: {}", self.adapter())
    }

    fn evaluate(&mut self, batch: &Batch, want_sensors: bool) -> Result<Evaluated, EvalError> {
        check_batch(&self.scene, batch)?;
        let mut all = Evaluated {
            metrics: Vec::with_capacity(batch.len()),
            sensors: want_sensors.then(Vec::new),
            collisions: want_sensors.then(Vec::new),
        };
        let mut start = 0;
        while start < batch.len() {
            let n = (batch.len() - start).min(self.capacity);
            let part = self.run(batch, start, n, want_sensors)?;
            all.metrics.extend(part.metrics);
            if let (Some(a), Some(b)) = (&mut all.sensors, part.sensors) {
                a.extend(b);
            }
            if let (Some(a), Some(b)) = (&mut all.collisions, part.collisions) {
                a.extend(b);
            }
            start += n;
        }
        Ok(all)
    }

    /// On a hardware GPU, whose cost is per submission. Not on a software rasterizer
    /// (lavapipe), whose cost is per candidate like the CPU's: there whole chains
    /// evaluate 2.5 times the candidates for the same runs (305,000 against 120,000
    /// for 100 grasps of bunny_146148) and took 2.3 times as long.
    fn speculates(&self) -> bool {
        !self.ctx.is_software()
    }

    fn stats(&self) -> EvalStats {
        self.stats
    }
}
