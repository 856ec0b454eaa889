// The flat BVH as uploaded from mesh::Bvh. Twin: mesh::BvhNode.
// Interior node (count == 0): children at left_first and left_first + 1.
// Leaf: triangles left_first .. left_first + count of the leaf-ordered triangle array.
struct BvhNode {
    min: vec3<f32>,
    left_first: u32,
    max: vec3<f32>,
    count: u32,
}
