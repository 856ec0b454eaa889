//! Thumbnails on the GPU (wgpu render pipelines, headless; lavapipe included): the
//! object and the posed hand, lit, seen from a camera that frames the hand and the
//! part of the object it holds. The object is uploaded once; each thumbnail uploads
//! only the hand. Contact sheets lay thumbnails out in a grid.

use glam::Vec3;
use image::{Rgb, RgbImage};
use wgpu::util::DeviceExt;

use crate::gpu::structs::{ThumbnailCamera, ThumbnailJoints};
use crate::gpu::{GpuContext, GpuError};
use crate::hand::{Hand, Side, WristPose};
use crate::mesh::DisplayMesh;
use crate::mesh::Mesh;
use rapier3d::parry::math::Vector;
use rapier3d::parry::query::{PointQuery, Ray, RayCast};
use rapier3d::parry::shape::{FeatureId, TriMesh};

/// How many directions around the hand a thumbnail's view is chosen from.
pub const VIEWS: usize = 48;
/// Towards the thumb in the hand frame (+y on a right hand, -y on a left one).
fn thumb_side(side: Side) -> Vec3 {
    match side {
        Side::Right => Vec3::Y,
        Side::Left => Vec3::NEG_Y,
    }
}

/// Default thumbnail size in pixels.
pub const DEFAULT_SIZE: u32 = 256;
/// Objects with more triangles are drawn from a simplified copy of this many: at
/// thumbnail size (256 pixels) the difference does not show, and drawing takes half
/// the time of 20,000.
pub const DISPLAY_TRIANGLES: usize = 10_000;
pub const OBJECT_COLOUR: [f32; 3] = [0.70, 0.72, 0.76];
pub const HAND_COLOUR: [f32; 3] = [0.90, 0.62, 0.48];
pub const BACKGROUND: [f64; 3] = [1.0, 1.0, 1.0];

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Vertex {
    position: [f32; 3],
    normal: [f32; 3],
    colour: [f32; 3],
}

fn vertices(positions: &[Vec3], normals: &[Vec3], colour: [f32; 3]) -> Vec<Vertex> {
    positions
        .iter()
        .zip(normals)
        .map(|(p, n)| Vertex {
            position: p.to_array(),
            normal: n.to_array(),
            colour,
        })
        .collect()
}

/// The skinned-hand pipeline, made on first use.
struct Skinned {
    pipeline: wgpu::RenderPipeline,
    joints: wgpu::Buffer,
    bind: wgpu::BindGroup,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct SkinVertex {
    position: [f32; 3],
    normal: [f32; 3],
    joints: [u32; 4],
    weights: [f32; 4],
}

pub struct Thumbnailer {
    skinned: Option<Skinned>,
    ctx: GpuContext,
    size: u32,
    pipeline: wgpu::RenderPipeline,
    camera: wgpu::Buffer,
    bind: wgpu::BindGroup,
    colour: wgpu::Texture,
    depth: wgpu::Texture,
    readback: wgpu::Buffer,
    object_vertices: wgpu::Buffer,
    object_indices: wgpu::Buffer,
    object_count: u32,
    object_bounds: (Vec3, Vec3),
    /// The drawn object, for which contacts a view sees ([`Thumbnailer::view`]).
    occluder: Option<TriMesh>,
}

impl Thumbnailer {
    /// Uploads the object to the process's GPU ([`GpuContext::shared`]).
    pub fn new(object: &Mesh, size: u32) -> Result<Thumbnailer, GpuError> {
        Thumbnailer::with_context(GpuContext::shared()?, object, size)
    }

    pub fn with_context(ctx: GpuContext, object: &Mesh, size: u32) -> Result<Thumbnailer, GpuError> {
        let simplified;
        let object = if object.triangles.len() > DISPLAY_TRIANGLES {
            simplified = crate::mesh::proxy::simplify(object, DISPLAY_TRIANGLES).0;
            &simplified
        } else {
            object
        };
        let device = &ctx.device;
        let format = wgpu::TextureFormat::Rgba8Unorm;
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x3];
        let pipeline = render_pipeline(&ctx, "thumbnail_vertex", std::mem::size_of::<Vertex>(), &attributes)?;
        let camera = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: std::mem::size_of::<ThumbnailCamera>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("thumbnail"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &crate::gpu::bindings::THUMBNAIL_VERTEX
                .entries(&[("camera", &camera)])
                .map_err(GpuError::Validation)?,
        });
        let extent = wgpu::Extent3d {
            width: size,
            height: size,
            depth_or_array_layers: 1,
        };
        let texture = |label: &str, format: wgpu::TextureFormat, usage: wgpu::TextureUsages| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let colour = texture(
            "colour",
            format,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let depth = texture(
            "depth",
            wgpu::TextureFormat::Depth32Float,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("thumbnail readback"),
            size: (row_bytes(size) * size) as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let normals = crate::mesh::vertex_normals(object);
        // An empty object (a hand alone) still gets buffers; it is not drawn.
        let mut vertex_bytes = bytemuck::cast_slice(&vertices(&object.positions, &normals, OBJECT_COLOUR)).to_vec();
        vertex_bytes.resize(vertex_bytes.len().max(std::mem::size_of::<Vertex>()), 0);
        let object_vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("object vertices"),
            contents: &vertex_bytes,
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices: Vec<u32> = object.triangles.iter().flatten().copied().collect();
        let mut index_bytes = bytemuck::cast_slice(&indices).to_vec();
        index_bytes.resize(index_bytes.len().max(12), 0);
        let object_indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("object indices"),
            contents: &index_bytes,
            usage: wgpu::BufferUsages::INDEX,
        });
        // No object: bounds that never meet the hand's.
        let object_bounds = object
            .bounds()
            .unwrap_or((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)));
        Ok(Thumbnailer {
            skinned: None,
            ctx,
            size,
            pipeline,
            camera,
            bind,
            colour,
            depth,
            readback,
            object_vertices,
            object_indices,
            object_count: indices.len() as u32,
            object_bounds,
            occluder: TriMesh::new(
                object.positions.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect(),
                object.triangles.clone(),
            )
            .ok(),
        })
    }

    pub fn adapter(&self) -> String {
        format!("{} ({:?})", self.ctx.info.name, self.ctx.info.backend)
    }

    /// The view of a hand alone (no object, no contacts): from the back of the hand,
    /// the thumb side and a little from the wrist.
    pub fn back_view(wrist: &WristPose, side: Side) -> Vec3 {
        let thumb_side = thumb_side(side);
        wrist
            .matrix()
            .transform_vector3(Vec3::Z + 0.8 * thumb_side - 0.3 * Vec3::X)
            .normalize_or(Vec3::Z)
    }

    /// Where `hand`'s sensors touch the drawn object (within 3 mm): each contact's
    /// point on the object and the object's outward normal there.
    pub fn contacts(&self, hand: &Hand, posture: &crate::hand::Posture, wrist: &WristPose) -> Vec<(Vec3, Vec3)> {
        let Some(m) = &self.occluder else {
            return Vec::new();
        };
        hand.sensor_centers(posture, wrist)
            .into_iter()
            .zip(&hand.sensors)
            .filter_map(|(c, sensor)| {
                let (proj, feature) = m.project_local_point_and_get_feature(Vector::new(c.x, c.y, c.z));
                let p = Vec3::new(proj.point.x, proj.point.y, proj.point.z);
                let face = match feature {
                    FeatureId::Face(i) => m.triangle(i).normal().map(|n| Vec3::new(n.x, n.y, n.z)),
                    _ => None,
                };
                let n = face.unwrap_or_else(|| (c - p).normalize_or_zero());
                ((c - p).length() - sensor.radius < 0.003 && n != Vec3::ZERO).then_some((p, n))
            })
            .collect()
    }

    /// Where a thumbnail looks from (a unit vector from the hand towards the camera):
    /// of [`VIEWS`] directions around the hand, those on the palm's side (more than
    /// 17 degrees above the palm's plane: from the back the hand hides its own
    /// contacts), the one that sees the most of the
    /// `contacts` (points on the object and its outward normals there): a contact is
    /// seen when it faces the camera (within 75 degrees) and nothing of the object
    /// lies between it and the camera; ties go to the view nearest the palm side
    /// (the palm, the thumb side, a little from the fingertips: where a grasp's
    /// contacts are). Without contacts, that palm-side view.
    pub fn view(&self, contacts: &[(Vec3, Vec3)], wrist: &WristPose, side: Side) -> Vec3 {
        let r = wrist.matrix();
        let thumb_side = thumb_side(side);
        let preferred = r
            .transform_vector3(Vec3::NEG_Z + 0.8 * thumb_side + 0.3 * Vec3::X)
            .normalize_or(Vec3::Z);
        // The palm side only: from the back the hand hides its own contacts.
        let palm = r.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::Z);
        let seen = |d: Vec3| -> usize {
            contacts
                .iter()
                .filter(|(p, n)| {
                    n.dot(d) > 0.26
                        && self.occluder.as_ref().is_none_or(|m| {
                            let o = *p + 0.002 * *n;
                            let ray = Ray::new(Vector::new(o.x, o.y, o.z), Vector::new(d.x, d.y, d.z));
                            m.cast_local_ray(&ray, 10.0, false).is_none()
                        })
                })
                .count()
        };
        let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
        (0..VIEWS)
            .map(|k| {
                // A Fibonacci sphere of directions, turned with the hand.
                let z = 1.0 - 2.0 * (k as f32 + 0.5) / VIEWS as f32;
                let (s, c) = (golden * k as f32).sin_cos();
                let q = (1.0 - z * z).sqrt();
                r.transform_vector3(Vec3::new(q * c, q * s, z)).normalize_or(Vec3::Z)
            })
            .filter(|d| d.dot(palm) > 0.3)
            .chain(std::iter::once(preferred))
            .map(|d| (seen(d), d.dot(preferred), d))
            .max_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)))
            .map_or(preferred, |(_, _, d)| d)
    }

    /// The camera for a hand: it frames the hand and the object's part near it, seen
    /// from `dir` (see [`Thumbnailer::view`]; a left hand's picture is the mirror
    /// image of a right hand's).
    fn camera(&self, hand: &DisplayMesh, wrist: &WristPose, dir: Vec3) -> ThumbnailCamera {
        let (mut lo, mut hi) = hand.positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(a, b), p| (a.min(*p), b.max(*p)),
        );
        // Add the object, clipped to a margin around the hand.
        let margin = Vec3::splat(0.05);
        let (olo, ohi) = self.object_bounds;
        let (clo, chi) = (olo.max(lo - margin), ohi.min(hi + margin));
        if clo.cmple(chi).all() {
            lo = lo.min(clo);
            hi = hi.max(chi);
        }
        let centre = 0.5 * (lo + hi);
        let radius = (0.5 * (hi - lo).length()).max(0.02);
        let distal = wrist.matrix().transform_vector3(Vec3::X);
        let fov = 35f32.to_radians();
        let distance = radius / (0.5 * fov).sin() * 1.05;
        let eye = centre + dir * distance;
        let up = if dir.cross(distal).length_squared() > 1e-4 {
            distal
        } else {
            Vec3::Y
        };
        let view = glam::camera::rh::view::look_at_mat4(eye, centre, up);
        // wgpu clip space: z in [0, 1], y up (the DirectX convention).
        let proj = glam::camera::rh::proj::directx::perspective(
            fov,
            1.0,
            (distance - 2.0 * radius).max(1e-3),
            distance + 2.0 * radius,
        );
        let light = (dir + 0.5 * up).normalize_or(dir);
        ThumbnailCamera {
            view_proj: (proj * view).to_cols_array_2d(),
            light: light.extend(0.35).to_array(),
            eye: eye.extend(1.0).to_array(),
        }
    }

    /// One thumbnail of a skinned glTF hand (skinned on the GPU) and the object:
    /// `matrices` from [`crate::hand::gltf_hand::SkinnedMesh::joint_matrices`],
    /// `bounds` the posed hand's points (joints and tips) for framing.
    pub fn render_skinned(
        &mut self,
        skin: &crate::hand::gltf_hand::SkinnedMesh,
        matrices: &[glam::Mat4],
        bounds: &[Vec3],
        wrist: &WristPose,
        view: Vec3,
    ) -> Result<RgbImage, GpuError> {
        if matrices.len() > 32 {
            return Err(GpuError::Validation(format!(
                "{} skin joints: the thumbnail renderer takes 32",
                matrices.len()
            )));
        }
        if self.skinned.is_none() {
            self.skinned = Some(self.skinned_pipeline()?);
        }
        let device = &self.ctx.device;
        let frame = DisplayMesh {
            positions: bounds.to_vec(),
            ..Default::default()
        };
        let camera = self.camera(&frame, wrist, view);
        self.ctx
            .queue
            .write_buffer(&self.camera, 0, bytemuck::bytes_of(&camera));
        let mut joints = ThumbnailJoints {
            matrices: [glam::Mat4::IDENTITY.to_cols_array_2d(); 32],
        };
        for (k, m) in matrices.iter().enumerate() {
            joints.matrices[k] = m.to_cols_array_2d();
        }
        let sk = self.skinned.as_ref().expect("made above");
        self.ctx.queue.write_buffer(&sk.joints, 0, bytemuck::bytes_of(&joints));
        let flat = vec![Vec3::Z; skin.positions.len()];
        let normals = if skin.normals.len() == skin.positions.len() {
            &skin.normals
        } else {
            &flat
        };
        let verts: Vec<SkinVertex> = (0..skin.positions.len())
            .map(|i| SkinVertex {
                position: skin.positions[i].to_array(),
                normal: normals[i].to_array(),
                joints: skin.joints[i].map(u32::from),
                weights: skin.weights[i],
            })
            .collect();
        let vb = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("skin vertices"),
            contents: bytemuck::cast_slice(&verts),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices: Vec<u32> = skin.triangles.iter().flatten().copied().collect();
        let ib = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("skin indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let n = indices.len() as u32;
        self.draw(|pass, me| {
            let sk = me.skinned.as_ref().expect("made above");
            pass.set_pipeline(&sk.pipeline);
            pass.set_bind_group(0, &sk.bind, &[]);
            pass.set_vertex_buffer(0, vb.slice(..));
            pass.set_index_buffer(ib.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..n, 0, 0..1);
        })
    }

    fn skinned_pipeline(&self) -> Result<Skinned, GpuError> {
        let device = &self.ctx.device;
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Uint32x4, 3 => Float32x4];
        let pipeline = render_pipeline(
            &self.ctx,
            "thumbnail_skinned_vertex",
            std::mem::size_of::<SkinVertex>(),
            &attributes,
        )?;
        let joints = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("skin joints"),
            size: std::mem::size_of::<ThumbnailJoints>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("thumbnail skinned"),
            layout: &pipeline.get_bind_group_layout(0),
            entries: &crate::gpu::bindings::THUMBNAIL_SKINNED_VERTEX
                .entries(&[("camera", &self.camera), ("joints", &joints)])
                .map_err(GpuError::Validation)?,
        });
        Ok(Skinned { pipeline, joints, bind })
    }

    /// One thumbnail: the object and the posed hand.
    pub fn render(&mut self, hand: &DisplayMesh, wrist: &WristPose, view: Vec3) -> Result<RgbImage, GpuError> {
        let device = &self.ctx.device;
        let camera = self.camera(hand, wrist, view);
        self.ctx
            .queue
            .write_buffer(&self.camera, 0, bytemuck::bytes_of(&camera));
        let hand_vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("hand vertices"),
            contents: bytemuck::cast_slice(&vertices(&hand.positions, &hand.normals, HAND_COLOUR)),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices: Vec<u32> = hand.triangles.iter().flatten().copied().collect();
        let hand_indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("hand indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let n = indices.len() as u32;
        self.draw(|pass, me| {
            pass.set_pipeline(&me.pipeline);
            pass.set_bind_group(0, &me.bind, &[]);
            pass.set_vertex_buffer(0, hand_vertices.slice(..));
            pass.set_index_buffer(hand_indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..n, 0, 0..1);
        })
    }

    /// Clears, draws the object, then whatever `hand` draws, and reads the image back.
    fn draw(&self, hand: impl FnOnce(&mut wgpu::RenderPass, &Thumbnailer)) -> Result<RgbImage, GpuError> {
        let device = &self.ctx.device;
        let colour_view = self.colour.create_view(&Default::default());
        let depth_view = self.depth.create_view(&Default::default());
        let size = self.size;
        self.ctx.checked(|| {
            let mut encoder = device.create_command_encoder(&Default::default());
            {
                let [r, g, b] = BACKGROUND;
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("thumbnail"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &colour_view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &depth_view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &self.bind, &[]);
                if self.object_count > 0 {
                    pass.set_vertex_buffer(0, self.object_vertices.slice(..));
                    pass.set_index_buffer(self.object_indices.slice(..), wgpu::IndexFormat::Uint32);
                    pass.draw_indexed(0..self.object_count, 0, 0..1);
                }
                hand(&mut pass, self);
            }
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.colour,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &self.readback,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(row_bytes(size)),
                        rows_per_image: Some(size),
                    },
                },
                wgpu::Extent3d {
                    width: size,
                    height: size,
                    depth_or_array_layers: 1,
                },
            );
            self.ctx.queue.submit([encoder.finish()]);
        })?;
        let stride = row_bytes(size) as usize;
        let data = self.ctx.map_read(&self.readback, (stride * size as usize) as u64)?;
        Ok(RgbImage::from_fn(size, size, |x, y| {
            let o = y as usize * stride + 4 * x as usize;
            Rgb([data[o], data[o + 1], data[o + 2]])
        }))
    }
}

/// A thumbnail pipeline: the vertex stage `vertex` over one buffer of `stride`-byte
/// vertices, the shared fragment stage, depth-tested into RGBA8.
fn render_pipeline(
    ctx: &GpuContext,
    vertex: &str,
    stride: usize,
    attributes: &[wgpu::VertexAttribute],
) -> Result<wgpu::RenderPipeline, GpuError> {
    let device = &ctx.device;
    let shader =
        |name: &str| crate::gpu::shaders::module(device, name).map_err(|e| GpuError::Validation(e.to_string()));
    let (vs, fs) = (shader(vertex)?, shader("thumbnail_fragment")?);
    ctx.checked(|| {
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(vertex),
            layout: None,
            vertex: wgpu::VertexState {
                module: &vs,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: stride as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &fs,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::TextureFormat::Rgba8Unorm.into())],
            }),
            multiview_mask: None,
            cache: None,
        })
    })
}

/// Bytes per row of a copy, padded to wgpu's 256-byte alignment.
fn row_bytes(size: u32) -> u32 {
    (4 * size).div_ceil(256) * 256
}

/// Thumbnails in a grid, `columns` wide.
pub fn contact_sheet(thumbnails: &[RgbImage], columns: u32) -> RgbImage {
    let size = thumbnails.first().map_or(DEFAULT_SIZE, |t| t.width());
    let columns = columns.max(1).min(thumbnails.len().max(1) as u32);
    let rows = (thumbnails.len() as u32).div_ceil(columns).max(1);
    let gap = 4;
    let mut sheet = RgbImage::from_pixel(
        columns * (size + gap) + gap,
        rows * (size + gap) + gap,
        Rgb([235, 235, 235]),
    );
    for (i, t) in thumbnails.iter().enumerate() {
        let (c, r) = (i as u32 % columns, i as u32 / columns);
        image::imageops::overlay(
            &mut sheet,
            t,
            (gap + c * (size + gap)) as i64,
            (gap + r * (size + gap)) as i64,
        );
    }
    sheet
}

/// One thumbnail of a grasp: the glTF hand skinned on the GPU when there is a skin,
/// else the hand's capsules.
pub fn grasp_thumbnail(
    t: &mut Thumbnailer,
    hand: &Hand,
    skin: Option<&crate::hand::gltf_hand::SkinnedMesh>,
    posture: &crate::hand::Posture,
    wrist: &crate::hand::WristPose,
) -> Result<RgbImage, GpuError> {
    let view = t.view(&t.contacts(hand, posture, wrist), wrist, hand.side);
    Ok(match skin {
        Some(s) => {
            let pose = hand.forward(posture);
            let m = wrist.matrix();
            let bounds: Vec<glam::Vec3> = pose
                .positions
                .iter()
                .chain(&pose.tips)
                .chain(std::iter::once(&glam::Vec3::ZERO))
                .map(|p| m.transform_point3(*p))
                .collect();
            t.render_skinned(s, &s.joint_matrices(hand, posture, wrist), &bounds, wrist, view)?
        }
        None => t.render(&crate::hand::shape::posed_hand(hand, posture, wrist), wrist, view)?,
    })
}
