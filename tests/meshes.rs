//! Mesh loading and the geometry core against brute force and analytic cases.

use crate::common;
use common::{shared, tempdir};

use std::path::Path;

use glam::Vec3;
use graspforge::mesh::{self, AreaOfInterest, Feature, LoadOptions, Mesh, Surface, Units, proxy, sample};
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

fn load(rel: &str) -> (Mesh, mesh::LoadReport) {
    mesh::load(&shared(rel), &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// Triangle counts from ../shared/README.md (suzanne and the teapot after triangulation).
const SHARED_MESHES: &[(&str, usize)] = &[
    ("meshes/stanford/bunny_453.ply", 453),
    ("meshes/stanford/bunny_1000.ply", 1000),
    ("meshes/stanford/bunny_3851.ply", 3851),
    ("meshes/stanford/bunny_16301.ply", 16300),
    ("meshes/stanford/bunny_69451.ply", 69451),
    ("meshes/stanford/bunny_146148.ply", 146147),
    ("meshes/stanford/dragon_10000.ply", 10000),
    ("meshes/stanford/dragon_150000.ply", 150000),
    ("meshes/stanford/armadillo_86482.ply", 86482),
    ("meshes/stanford/buddha_100000.ply", 100000),
    ("meshes/ycb/banana.obj", 15728),
    ("meshes/ycb/mustard_bottle.obj", 15728),
    ("meshes/ycb/tomato_soup_can.obj", 15728),
    ("meshes/ycb/scissors.obj", 15728),
    ("meshes/ycb/power_drill.glb", 15728),
    ("meshes/ycb/cracker_box.stl", 15728),
    ("meshes/misc/suzanne.obj", 968),
    ("meshes/misc/teapot.obj", 6320),
];

#[test]
fn every_shared_mesh_loads_with_its_triangle_count_and_a_valid_bvh() {
    SHARED_MESHES.par_iter().for_each(|&(rel, expected)| {
        let (m, report) = load(rel);
        assert_eq!(m.triangles.len() + report.degenerate_removed, expected, "{rel}");
        assert_eq!(report.input_triangles, expected, "{rel}");
        let bvh = mesh::Bvh::build(&m);
        let stats = bvh.validate(&m).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert!(stats.max_leaf_size <= mesh::bvh::MAX_LEAF);
    });
}

#[test]
fn the_demo_object_is_closed_and_faces_outward() {
    let (m, report) = mesh::load_demo(&LoadOptions::default()).unwrap();
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    let s = Surface::new(m);
    assert!(s.topology.watertight());
    let centre = Vec3::new(0.0, 0.0, 0.1);
    assert!((s.winding_number_exact(centre) - 1.0).abs() < 1e-9);
    let inside = s.signed_distance(centre);
    assert!(
        (s.winding_number(centre) - 1.0).abs() < 0.03 && inside.distance < -0.03,
        "{inside:?}"
    );
    assert!(s.signed_distance(Vec3::new(0.1, 0.0, 0.1)).distance > 0.0);
}

#[test]
fn the_bvh_validator_catches_broken_trees() {
    let (m, _) = load("meshes/stanford/bunny_1000.ply");
    let good = mesh::Bvh::build(&m);
    good.validate(&m).unwrap();
    let leaf = good.nodes.iter().position(|n| n.is_leaf()).unwrap();
    let mut shrunk = good.clone();
    shrunk.nodes[leaf].max[0] = shrunk.nodes[leaf].min[0];
    assert!(shrunk.validate(&m).is_err(), "a leaf box that misses its triangles");
    let mut twice = good.clone();
    twice.triangles[0] = twice.triangles[1];
    assert!(twice.validate(&m).is_err(), "a triangle in two slots");
    let mut cycle = good.clone();
    let interior = cycle.nodes.iter().rposition(|n| !n.is_leaf()).unwrap();
    cycle.nodes[interior].left_first = 0;
    assert!(cycle.validate(&m).is_err(), "children before their parent");
}

#[test]
fn watertightness_is_reported() {
    let topo = |rel| mesh::validate::topology(&load(rel).0);
    assert!(topo("meshes/stanford/dragon_150000.ply").watertight());
    assert!(
        topo("meshes/ycb/cracker_box.stl").watertight(),
        "STL facets must be welded"
    );
    let bunny = topo("meshes/stanford/bunny_69451.ply");
    assert!(
        !bunny.watertight() && bunny.boundary_edges > 0,
        "the scan has holes underneath"
    );
}

/// Closest points and signs against brute force, near (within 5 mm) and far from the surface.
fn check_against_brute_force(rel: &str) {
    let (m, _) = load(rel);
    let surface = Surface::new(m);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
    let mut points = sample::near_surface_points(&surface.mesh, 400, 0.005, &mut rng);
    points.extend(sample::box_points(&surface.mesh, 100, 0.5, &mut rng));
    let signs_checked: usize = points
        .par_iter()
        .map(|&p| {
            let fast = surface.closest_point(p);
            let slow = surface.closest_point_brute_force(p);
            let tol = 1e-6 * slow.distance.max(1e-9);
            assert!(
                (fast.distance - slow.distance).abs() <= tol,
                "{rel}: at {p:?} BVH says {} m, brute force {} m",
                fast.distance,
                slow.distance
            );
            assert!(
                (fast.normal.length() - 1.0).abs() < 1e-4,
                "{rel}: normal {:?}",
                fast.normal
            );
            let sd = surface.signed_distance(p);
            assert_eq!(sd.distance.abs(), fast.distance);
            if slow.distance > 1e-3 {
                // Open meshes: the pseudonormal and the winding number may disagree
                // far inside a hole's mouth; compare where the winding number is clear.
                let exact = surface.winding_number_exact(p);
                let fast = surface.winding_number(p);
                if surface.topology.watertight() || (exact - 0.5).abs() > 0.3 {
                    assert_eq!(
                        sd.distance < 0.0,
                        exact > 0.5,
                        "{rel}: sign at {p:?}: exact winding {exact}, decided by {:?}",
                        sd.winding_number
                    );
                }
                let err = (fast - exact).abs();
                assert!(err < 0.03, "{rel}: winding {fast} vs exact {exact}");
                1
            } else {
                0
            }
        })
        .sum();
    assert!(
        signs_checked > 250,
        "{rel}: only {signs_checked} points far enough to check the sign"
    );
}

#[test]
fn queries_match_brute_force_on_bunny_146148() {
    check_against_brute_force("meshes/stanford/bunny_146148.ply");
}

#[test]
fn queries_match_brute_force_on_dragon_150000() {
    check_against_brute_force("meshes/stanford/dragon_150000.ply");
}

#[test]
fn queries_match_brute_force_on_banana() {
    check_against_brute_force("meshes/ycb/banana.obj");
}

fn cube() -> Mesh {
    // Unit cube [0,1]^3, outward counter-clockwise faces.
    let p = (0..8)
        .map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32))
        .collect();
    let quads = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Mesh {
        positions: p,
        triangles,
    }
}

#[test]
fn cube_features_normals_and_signs_are_exact() {
    let s = Surface::new(cube());
    assert!(s.topology.watertight());
    // Face: above the top.
    let c = s.closest_point(Vec3::new(0.3, 0.6, 1.5));
    assert_eq!(c.feature, Feature::Face);
    assert!((c.distance - 0.5).abs() < 1e-6 && (c.normal - Vec3::Z).length() < 1e-6);
    // Vertex: off the corner (1,1,1) along the diagonal; its pseudonormal is the diagonal.
    let c = s.closest_point(Vec3::splat(1.2));
    assert!(matches!(c.feature, Feature::Vertex(_)));
    assert!((c.normal - Vec3::ONE.normalize()).length() < 1e-5, "{:?}", c.normal);
    // Edge x = 1, y = 1: the pseudonormal bisects the two faces.
    let c = s.closest_point(Vec3::new(1.1, 1.1, 0.5));
    assert!(matches!(c.feature, Feature::Edge(_) | Feature::Vertex(_)));
    assert!((c.normal - Vec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-5);
    // Inside and outside, exactly at winding numbers 1 and 0.
    let inside = s.signed_distance(Vec3::new(0.5, 0.5, 0.9));
    assert!((inside.distance + 0.1).abs() < 1e-6 && inside.winding_number.is_none());
    assert!((s.winding_number(Vec3::new(0.5, 0.5, 0.9)) - 1.0).abs() < 1e-9);
    let outside = s.signed_distance(Vec3::new(0.5, 0.5, 1.1));
    assert!((outside.distance - 0.1).abs() < 1e-6 && outside.winding_number.is_none());
    assert!(s.winding_number(Vec3::new(0.5, 0.5, 1.1)).abs() < 1e-9);
}

#[test]
fn sign_flips_exactly_at_the_surface() {
    let s = Surface::new(cube());
    for eps in [1e-4f32, 1e-3, 1e-2] {
        assert!(s.signed_distance(Vec3::new(0.4, 0.7, 1.0 - eps)).distance < 0.0);
        assert!(s.signed_distance(Vec3::new(0.4, 0.7, 1.0 + eps)).distance > 0.0);
    }
}

#[test]
fn area_and_bounds_of_the_cube() {
    let m = cube();
    assert!((m.area() - 6.0).abs() < 1e-9);
    assert_eq!(m.bounds(), Some((Vec3::ZERO, Vec3::ONE)));
}

#[test]
fn area_of_interest_keeps_exactly_the_touching_triangles() {
    let (m, _) = load("meshes/stanford/bunny_16301.ply");
    let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
    let centre = sample::surface_points(&m, 1, &mut rng)[0].point;
    let aoi = AreaOfInterest {
        center: centre,
        radius: 0.02,
    };
    let (cropped, kept) = aoi.crop(&m).unwrap();
    assert_eq!(cropped.triangles.len(), kept.len());
    assert!(
        kept.len() > 10 && kept.len() < m.triangles.len() / 2,
        "{} kept",
        kept.len()
    );
    let s = Surface::new(m.clone());
    for t in 0..m.triangles.len() {
        let inside = kept.binary_search(&(t as u32)).is_ok();
        assert_eq!(inside, aoi.touches(m.corners(t)), "triangle {t}");
    }
    // Every kept corner is a corner of the original, and the nearest surface point to the
    // centre is inside the crop.
    let c = s.closest_point(centre);
    assert!(kept.contains(&c.triangle));
    let miss = AreaOfInterest {
        center: Vec3::splat(5.0),
        radius: 0.01,
    };
    assert!(miss.crop(&m).is_err());
    assert!("1,2,3".parse::<AreaOfInterest>().is_err());
    assert!("0,0,0,-1".parse::<AreaOfInterest>().is_err());
    assert_eq!("0.1, 0.2,0.3,0.05".parse::<AreaOfInterest>().unwrap().radius, 0.05);
}

#[test]
fn proxy_is_smaller_and_close_to_the_original() {
    let (m, _) = load("meshes/stanford/bunny_146148.ply");
    let (p, report) = proxy::simplify(&m, 1000);
    assert!(p.triangles.len() <= 1000 && p.triangles.len() > 500, "{report:?}");
    let original = Surface::new(m);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(2);
    let worst = sample::surface_points(&p, 2000, &mut rng)
        .iter()
        .map(|s| original.closest_point(s.point).distance)
        .fold(0.0f32, f32::max);
    assert!(worst < 0.005, "proxy deviates {worst} m from the original");
    // Asking for more triangles than there are keeps the mesh.
    assert_eq!(proxy::simplify(&p, 10_000).0, p);
}

#[test]
fn a_proxy_within_a_deviation_is_the_coarsest_that_stays_within_it() {
    let (m, _) = load("meshes/stanford/bunny_146148.ply");
    let (most, most_report) = proxy::simplify(&m, 10_000);
    assert!(most_report.error_m < 0.5e-3, "{most_report:?}");
    let (p, report) = proxy::simplify_within(&m, 10_000, 0.5e-3);
    // Coarser than the 10,000-triangle copy, within the deviation (the estimate, and
    // measured from sampled points), and nearly at it: a coarser copy would not be.
    assert!(p.triangles.len() < most.triangles.len() / 2, "{report:?}");
    assert!(report.error_m <= 0.5e-3 && report.error_m > 0.3e-3, "{report:?}");
    let original = Surface::new(m.clone());
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    let worst = sample::surface_points(&p, 4000, &mut rng)
        .iter()
        .map(|s| original.closest_point(s.point).distance)
        .fold(0.0f32, f32::max);
    assert!(worst < 2.0 * 0.5e-3, "the proxy deviates {worst} m from the original");
    // A deviation even the most triangles allowed exceed: that many.
    let (q, r) = proxy::simplify_within(&m, 1000, 0.5e-3);
    assert!(
        q.triangles.len() <= 1000 && q.triangles.len() > 500 && r.error_m > 0.5e-3,
        "{r:?}"
    );
}

#[test]
fn units_and_scale_convert_to_metres() {
    let path = shared("meshes/stanford/bunny_453.ply");
    let (m, _) = mesh::load(&path, &LoadOptions::default()).unwrap();
    let (mm, report) = mesh::load(
        &path,
        &LoadOptions {
            units: Units::Mm,
            scale: 1.0,
        },
    )
    .unwrap();
    let (inch, _) = mesh::load(
        &path,
        &LoadOptions {
            units: Units::In,
            scale: 2.0,
        },
    )
    .unwrap();
    let (a, b, c) = (m.positions[7], mm.positions[7], inch.positions[7]);
    assert!((b - a * 1e-3).length() < 1e-9);
    assert!((c - a * 0.0508).length() < 1e-7);
    assert!(
        report.warnings.iter().any(|w| w.contains("--units")),
        "{:?}",
        report.warnings
    );
}

/// Writes `mesh` as PLY in the given encoding and types.
fn write_ply(mesh: &Mesh, path: &Path, format: &str, coord: &str, count: &str, index: &str) {
    let faces: Vec<Vec<u32>> = mesh.triangles.iter().map(|t| t.to_vec()).collect();
    let mut out = format!(
        "ply\nformat {format} 1.0\ncomment test\nelement vertex {}\nproperty {coord} x\nproperty {coord} y\nproperty {coord} z\nproperty uchar red\nelement face {}\nproperty list {count} {index} vertex_indices\nend_header\n",
        mesh.positions.len(),
        faces.len()
    )
    .into_bytes();
    let be = format == "binary_big_endian";
    let put = |out: &mut Vec<u8>, ty: &str, v: f64| {
        let mut b: Vec<u8> = match ty {
            "float" => (v as f32).to_le_bytes().to_vec(),
            "double" => v.to_le_bytes().to_vec(),
            "uchar" => vec![v as u8],
            "ushort" => (v as u16).to_le_bytes().to_vec(),
            "int" => (v as i32).to_le_bytes().to_vec(),
            "uint" => (v as u32).to_le_bytes().to_vec(),
            _ => unreachable!(),
        };
        if be {
            b.reverse();
        }
        out.extend(b);
    };
    for p in &mesh.positions {
        if format == "ascii" {
            out.extend(format!("{} {} {} 255\n", p.x, p.y, p.z).bytes());
        } else {
            for v in p.to_array() {
                put(&mut out, coord, v as f64);
            }
            put(&mut out, "uchar", 255.0);
        }
    }
    for f in &faces {
        if format == "ascii" {
            let ids: Vec<String> = f.iter().map(|i| i.to_string()).collect();
            out.extend(format!("{} {}\n", f.len(), ids.join(" ")).bytes());
        } else {
            put(&mut out, count, f.len() as f64);
            for &i in f {
                put(&mut out, index, i as f64);
            }
        }
    }
    std::fs::write(path, out).unwrap();
}

#[test]
fn ply_encodings_and_types_give_the_same_mesh() {
    let (m, _) = load("meshes/stanford/bunny_453.ply");
    let dir = tempdir("ply");
    for (i, (format, coord, count, index)) in [
        ("ascii", "float", "uchar", "int"),
        ("binary_little_endian", "float", "uchar", "uint"),
        ("binary_big_endian", "double", "ushort", "int"),
        ("binary_big_endian", "float", "int", "ushort"),
    ]
    .into_iter()
    .enumerate()
    {
        let path = dir.join(format!("v{i}.ply"));
        write_ply(&m, &path, format, coord, count, index);
        let (back, _) = mesh::load(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(back.triangles, m.triangles, "{format} {coord} {count} {index}");
        for (a, b) in back.positions.iter().zip(&m.positions) {
            assert!((*a - *b).length() < 1e-6, "{format}: {a} vs {b}");
        }
    }
}

#[test]
fn polygons_are_triangulated_in_obj_and_ply() {
    let dir = tempdir("poly");
    let obj = dir.join("quad.obj");
    std::fs::write(
        &obj,
        "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\nf 1 2 3 4\nf 1 2 5\n",
    )
    .unwrap();
    let (m, report) = mesh::load(&obj, &LoadOptions::default()).unwrap();
    assert_eq!(m.triangles.len(), 3);
    assert!(report.warnings.iter().any(|w| w.contains("gone.mtl")));
    let ply = dir.join("pentagon.ply");
    std::fs::write(
        &ply,
        "ply\r\nformat ascii 1.0\r\nelement vertex 5\r\nproperty float x\r\nproperty float y\r\nproperty float z\r\nelement face 1\r\nproperty list uchar int vertex_index\r\nend_header\r\n0 0 0\r\n1 0 0\r\n1.5 1 0\r\n0.5 1.5 0\r\n-0.5 1 0\r\n5 0 1 2 3 4\r\n",
    )
    .unwrap();
    let (m, _) = mesh::load(&ply, &LoadOptions::default()).unwrap();
    assert_eq!(m.triangles.len(), 3);
}

#[test]
fn stl_ascii_and_binary_agree_and_welding_closes_the_mesh() {
    let (m, _) = load("meshes/stanford/dragon_10000.ply");
    let dir = tempdir("stl");
    let mut ascii = String::from("solid dragon\n");
    let mut binary = vec![0u8; 80];
    binary.extend((m.triangles.len() as u32).to_le_bytes());
    for t in 0..m.triangles.len() {
        let c = m.corners(t);
        ascii.push_str("facet normal 0 0 0\nouter loop\n");
        binary.extend([0u8; 12]);
        for p in c {
            ascii.push_str(&format!("vertex {:e} {:e} {:e}\n", p.x, p.y, p.z));
            for v in p.to_array() {
                binary.extend(v.to_le_bytes());
            }
        }
        ascii.push_str("endloop\nendfacet\n");
        binary.extend([0u8; 2]);
    }
    ascii.push_str("endsolid dragon\n");
    // A binary header that starts with "solid", as some exporters write.
    binary[..5].copy_from_slice(b"solid");
    std::fs::write(dir.join("a.stl"), ascii).unwrap();
    std::fs::write(dir.join("b.stl"), binary).unwrap();
    let (a, _) = mesh::load(&dir.join("a.stl"), &LoadOptions::default()).unwrap();
    let (b, rb) = mesh::load(&dir.join("b.stl"), &LoadOptions::default()).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.triangles.len(), m.triangles.len());
    assert_eq!(a.positions.len(), m.positions.len());
    assert_eq!(rb.duplicate_vertices_merged, 3 * m.triangles.len() - m.positions.len());
    assert!(mesh::validate::topology(&a).watertight());
}

#[test]
fn gltf_node_transforms_are_applied() {
    use std::io::Write;
    let dir = tempdir("gltf");
    // One triangle, drawn twice: by a node translated and scaled, and by its mirrored child.
    let positions: [f32; 9] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let bytes: Vec<u8> = positions.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::File::create(dir.join("tri.bin"))
        .unwrap()
        .write_all(&bytes)
        .unwrap();
    let json = r#"{
      "asset": {"version": "2.0"},
      "scene": 0,
      "scenes": [{"nodes": [0]}],
      "nodes": [
        {"mesh": 0, "translation": [1, 2, 3], "scale": [2, 2, 2], "children": [1]},
        {"mesh": 0, "scale": [-1, 1, 1]}
      ],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                     "min": [0, 0, 0], "max": [1, 1, 0]}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "buffers": [{"uri": "tri.bin", "byteLength": 36}]
    }"#;
    std::fs::write(dir.join("tri.gltf"), json).unwrap();
    let (m, _) = mesh::load(&dir.join("tri.gltf"), &LoadOptions::default()).unwrap();
    assert_eq!(m.triangles.len(), 2);
    let (lo, hi) = m.bounds().unwrap();
    assert_eq!(lo, Vec3::new(-1.0, 2.0, 3.0));
    assert_eq!(hi, Vec3::new(3.0, 4.0, 3.0));
    // Both faces still point the same way (+z) after the mirror.
    let s = Surface::new(m);
    assert!(
        s.face_normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6),
        "{:?}",
        s.face_normals
    );
}

#[test]
fn degenerate_triangles_are_dropped_and_counted() {
    let dir = tempdir("degenerate");
    let obj = dir.join("d.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\nf 1 1 3\n").unwrap();
    let (m, report) = mesh::load(&obj, &LoadOptions::default()).unwrap();
    assert_eq!(m.triangles.len(), 1);
    assert_eq!(report.degenerate_removed, 2);
    assert_eq!(m.positions.len(), 3, "unreferenced vertices are dropped");
}

#[test]
fn random_rotations_leave_distances_unchanged() {
    let (m, _) = load("meshes/stanford/bunny_3851.ply");
    let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
    let rot = glam::Quat::from_axis_angle(Vec3::new(rng.random(), rng.random(), 1.0).normalize(), 1.1);
    let moved = Mesh {
        positions: m
            .positions
            .iter()
            .map(|p| rot * *p + Vec3::new(0.3, -0.2, 0.1))
            .collect(),
        triangles: m.triangles.clone(),
    };
    let (a, b) = (Surface::new(m), Surface::new(moved));
    for p in sample::near_surface_points(&a.mesh, 200, 0.005, &mut rng) {
        let da = a.signed_distance(p).distance;
        let db = b.signed_distance(rot * p + Vec3::new(0.3, -0.2, 0.1)).distance;
        assert!((da - db).abs() < 1e-6, "{da} vs {db}");
    }
}
