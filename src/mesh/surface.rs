//! A mesh prepared for queries: its BVH, triangle corners in leaf order, face, edge and
//! vertex pseudonormals, and the per-node data of the fast winding number.

use glam::{DMat3, DVec3, Vec3, Vec3A};

use super::Mesh;
use super::bvh::{Bvh, BvhStats};
use super::bvh4::Bvh4;
use super::triangle::face_normal;
use super::validate::{Topology, edge_faces};

/// Far-field data of one BVH node for the winding number (Barill et al. 2018): the
/// triangles' area-weighted normal sum (a dipole) and its second-order moment about
/// the node's area-weighted centre, and a radius that encloses the node.
#[derive(Clone, Copy, Debug, Default)]
pub struct WindingNode {
    pub center: DVec3,
    pub radius: f64,
    /// Sum over the node's triangles of area x unit normal.
    pub dipole: DVec3,
    /// Second-order moment: sum of area x normal (outer) (triangle centroid - centre).
    pub quadrupole: DMat3,
}

/// A triangle mesh with everything the closest-point and signed-distance queries need.
///
/// ```
/// use glam::Vec3;
/// use graspforge::mesh::{Mesh, Surface};
/// // A unit tetrahedron, faces outward.
/// let mesh = Mesh {
///     positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z],
///     triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
/// };
/// let surface = Surface::new(mesh);
/// let c = surface.closest_point(Vec3::new(0.2, 0.2, -1.0));
/// assert!((c.distance - 1.0).abs() < 1e-6);
/// assert!(surface.signed_distance(Vec3::splat(0.1)).distance < 0.0); // inside
/// ```
pub struct Surface {
    pub mesh: Mesh,
    pub bvh: Bvh,
    pub topology: Topology,
    /// Corners of the triangle in each leaf slot (the BVH's order).
    pub(crate) slot_corners: Vec<[Vec3; 3]>,
    /// The unit normal of the triangle in each leaf slot.
    pub(crate) slot_normals: Vec<Vec3A>,
    /// The BVH collapsed four-wide, for the CPU's queries (same leaves and slots).
    pub(crate) bvh4: Bvh4,
    /// Unit face normal of each mesh triangle.
    pub face_normals: Vec<Vec3>,
    /// For each mesh triangle, the unit pseudonormal of its edges 0 (v0-v1), 1, 2.
    pub edge_normals: Vec<[Vec3; 3]>,
    /// Angle-weighted unit pseudonormal of each vertex.
    pub vertex_normals: Vec<Vec3>,
    pub(crate) winding: Vec<WindingNode>,
    /// Per mesh triangle, which features touch an edge that is not shared by exactly
    /// two triangles (a hole's border or a non-manifold edge): bit `k` edge `k`, bit
    /// `3 + k` vertex `k`. Where the closest feature is closed, the pseudonormal gives
    /// the sign exactly; elsewhere the winding number decides.
    pub open_features: Vec<u8>,
}

impl Surface {
    pub fn new(mesh: Mesh) -> Surface {
        let bvh = Bvh::build(&mesh);
        let faces = edge_faces(&mesh);
        let topology = faces.topology();
        let n = mesh.triangles.len();
        let face_normals: Vec<Vec3> = (0..n)
            .map(|t| {
                let [a, b, c] = mesh.corners(t);
                face_normal(a, b, c)
            })
            .collect();

        let mut vertex_sum = vec![Vec3::ZERO; mesh.positions.len()];
        for (t, tri) in mesh.triangles.iter().enumerate() {
            let p = mesh.corners(t);
            for k in 0..3 {
                let e1 = (p[(k + 1) % 3] - p[k]).normalize_or_zero();
                let e2 = (p[(k + 2) % 3] - p[k]).normalize_or_zero();
                let angle = e1.dot(e2).clamp(-1.0, 1.0).acos();
                vertex_sum[tri[k] as usize] += angle * face_normals[t];
            }
        }
        let vertex_normals = vertex_sum.into_iter().map(Vec3::normalize_or_zero).collect();

        // An edge's pseudonormal weights each adjacent face by pi: a plain sum.
        let edge_normals = faces
            .triangle_edges
            .iter()
            .map(|edges| {
                std::array::from_fn(|k| {
                    faces
                        .faces(edges[k])
                        .iter()
                        .map(|&f| face_normals[f as usize])
                        .sum::<Vec3>()
                        .normalize_or_zero()
                })
            })
            .collect();

        let mut vertex_open = vec![false; mesh.positions.len()];
        for (e, &(a, b)) in faces.edges.iter().enumerate() {
            if faces.faces(e as u32).len() != 2 {
                vertex_open[a as usize] = true;
                vertex_open[b as usize] = true;
            }
        }
        let open_features = mesh
            .triangles
            .iter()
            .zip(&faces.triangle_edges)
            .map(|(tri, edges)| {
                (0..3).fold(0u8, |bits, k| {
                    let edge = (faces.faces(edges[k]).len() != 2) as u8;
                    let vertex = vertex_open[tri[k] as usize] as u8;
                    bits | edge << k | vertex << (3 + k)
                })
            })
            .collect();

        let slot_corners = bvh.triangles.iter().map(|&t| mesh.corners(t as usize)).collect();
        let slot_normals = bvh.triangles.iter().map(|&t| face_normals[t as usize].into()).collect();
        let winding = winding_nodes(&mesh, &bvh);
        let bvh4 = Bvh4::collapse(&bvh);
        Surface {
            mesh,
            bvh,
            topology,
            slot_corners,
            slot_normals,
            bvh4,
            face_normals,
            edge_normals,
            vertex_normals,
            winding,
            open_features,
        }
    }

    /// Checks the BVH (see [`Bvh::validate`]).
    pub fn validate(&self) -> Result<BvhStats, String> {
        self.bvh.validate(&self.mesh)
    }
}

/// Bottom-up: children always follow their parent in the node array.
fn winding_nodes(mesh: &Mesh, bvh: &Bvh) -> Vec<WindingNode> {
    let mut out = vec![WindingNode::default(); bvh.nodes.len()];
    let mut area = vec![0f64; bvh.nodes.len()];
    for i in (0..bvh.nodes.len()).rev() {
        let node = &bvh.nodes[i];
        let (mut dipole, mut weighted, mut total) = (DVec3::ZERO, DVec3::ZERO, 0f64);
        // (area x normal, centroid) of each triangle, or (dipole, centre) of each child.
        let mut parts: Vec<(DVec3, DVec3, DMat3)> = Vec::new();
        if node.is_leaf() {
            for &t in &bvh.triangles[node.left_first as usize..(node.left_first + node.count) as usize] {
                let [a, b, c] = mesh.corners(t as usize).map(|p| p.as_dvec3());
                let n2 = (b - a).cross(c - a);
                let a2 = n2.length() * 0.5;
                let centroid = (a + b + c) / 3.0;
                dipole += 0.5 * n2;
                weighted += a2 * centroid;
                total += a2;
                parts.push((0.5 * n2, centroid, DMat3::ZERO));
            }
        } else {
            for c in [node.left_first as usize, node.left_first as usize + 1] {
                dipole += out[c].dipole;
                weighted += area[c] * out[c].center;
                total += area[c];
                parts.push((out[c].dipole, out[c].center, out[c].quadrupole));
            }
        }
        let (lo, hi) = node.bounds();
        let center = if total > 0.0 {
            weighted / total
        } else {
            (0.5 * (lo + hi)).as_dvec3()
        };
        let quadrupole = parts.iter().fold(DMat3::ZERO, |m, &(n, x, q)| {
            let d = x - center;
            m + q + DMat3::from_cols(n * d.x, n * d.y, n * d.z)
        });
        // The farthest box corner bounds every triangle of the node.
        let radius = (0..8)
            .map(|k| {
                let corner = Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                corner.as_dvec3().distance(center)
            })
            .fold(0.0, f64::max);
        out[i] = WindingNode {
            center,
            radius,
            dipole,
            quadrupole,
        };
        area[i] = total;
    }
    out
}
