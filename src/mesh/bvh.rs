//! A bounding-volume hierarchy over a mesh's triangles: binned SAH, stored as a flat
//! array of 32-byte nodes that uploads to the GPU unchanged.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use super::Mesh;

/// Depth beyond which the builder stops using the SAH and halves leaves by index.
pub const MAX_DEPTH: usize = 48;
/// Entries a traversal stack needs: the deepest tree the builder can make, plus one
/// (MAX_DEPTH, then at most 32 halvings of a 2^32 range).
pub const STACK_SIZE: usize = MAX_DEPTH + 33;
/// Most triangles a leaf may hold.
pub const MAX_LEAF: usize = 8;
const BINS: usize = 16;
/// Cost of visiting a node relative to one triangle test, for the SAH.
const TRAVERSAL_COST: f32 = 1.0;

/// One node. Interior (`count == 0`): children at `left_first` and `left_first + 1`.
/// Leaf: triangles `left_first .. left_first + count` of [`Bvh::triangles`].
/// Mirrors `BvhNode` in `shaders/shared/bvh.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct BvhNode {
    pub min: [f32; 3],
    pub left_first: u32,
    pub max: [f32; 3],
    pub count: u32,
}

impl BvhNode {
    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }
    pub fn bounds(&self) -> (Vec3, Vec3) {
        (Vec3::from_array(self.min), Vec3::from_array(self.max))
    }
}

/// The tree: nodes (root first; children after their parent) and the triangle order.
#[derive(Clone, Debug)]
pub struct Bvh {
    pub nodes: Vec<BvhNode>,
    /// Leaf slot -> index into [`Mesh::triangles`].
    pub triangles: Vec<u32>,
}

/// What [`Bvh::validate`] measured on a valid tree.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct BvhStats {
    pub nodes: usize,
    pub leaves: usize,
    pub depth: usize,
    pub max_leaf_size: usize,
    /// SAH cost of the tree relative to a single leaf holding everything.
    pub sah_cost: f32,
}

#[derive(Clone, Copy)]
struct Aabb {
    lo: Vec3,
    hi: Vec3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        lo: Vec3::splat(f32::INFINITY),
        hi: Vec3::splat(f32::NEG_INFINITY),
    };
    fn grow(&mut self, o: &Aabb) {
        self.lo = self.lo.min(o.lo);
        self.hi = self.hi.max(o.hi);
    }
    fn grow_point(&mut self, p: Vec3) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }
    fn half_area(&self) -> f32 {
        let d = (self.hi - self.lo).max(Vec3::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

impl Bvh {
    /// Builds the tree with a binned surface-area heuristic (16 bins per axis).
    pub fn build(mesh: &Mesh) -> Bvh {
        let n = mesh.triangles.len();
        let boxes: Vec<Aabb> = (0..n)
            .map(|t| {
                let mut b = Aabb::EMPTY;
                mesh.corners(t).iter().for_each(|&p| b.grow_point(p));
                b
            })
            .collect();
        let centroids: Vec<Vec3> = boxes.iter().map(|b| 0.5 * (b.lo + b.hi)).collect();
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut nodes = vec![BvhNode::default()];
        // (node, start, end, depth)
        let mut work = vec![(0usize, 0usize, n, 0usize)];
        while let Some((node, start, end, depth)) = work.pop() {
            let mut bounds = Aabb::EMPTY;
            let mut cbounds = Aabb::EMPTY;
            for &t in &order[start..end] {
                bounds.grow(&boxes[t as usize]);
                cbounds.grow_point(centroids[t as usize]);
            }
            let count = end - start;
            let make_leaf = |nodes: &mut Vec<BvhNode>| {
                nodes[node] = BvhNode {
                    min: bounds.lo.to_array(),
                    left_first: start as u32,
                    max: bounds.hi.to_array(),
                    count: count as u32,
                };
            };
            if count <= 2 || (depth >= MAX_DEPTH && count <= MAX_LEAF) {
                make_leaf(&mut nodes);
                continue;
            }
            // Past MAX_DEPTH (only on pathological input) split by index, which ends
            // within log2(count) more levels.
            let split = if depth >= MAX_DEPTH {
                None
            } else {
                best_split(&order[start..end], &boxes, &centroids, &cbounds)
            };
            let leaf_cost = count as f32;
            let mid = match split {
                Some((axis, bin, cost)) if cost < leaf_cost || count > MAX_LEAF => {
                    let (lo, extent) = (cbounds.lo[axis], cbounds.hi[axis] - cbounds.lo[axis]);
                    let slice = &mut order[start..end];
                    let mut i = 0;
                    for j in 0..slice.len() {
                        if bin_of(centroids[slice[j] as usize][axis], lo, extent) < bin {
                            slice.swap(i, j);
                            i += 1;
                        }
                    }
                    start + i
                }
                None if count > MAX_LEAF => {
                    // All centroids coincide, or too deep: split by index.
                    start + count / 2
                }
                _ => {
                    make_leaf(&mut nodes);
                    continue;
                }
            };
            let left = nodes.len();
            nodes.push(BvhNode::default());
            nodes.push(BvhNode::default());
            nodes[node] = BvhNode {
                min: bounds.lo.to_array(),
                left_first: left as u32,
                max: bounds.hi.to_array(),
                count: 0,
            };
            work.push((left + 1, mid, end, depth + 1));
            work.push((left, start, mid, depth + 1));
        }
        Bvh {
            nodes,
            triangles: order,
        }
    }

    /// Checks every invariant a traversal relies on: children after their parent and
    /// inside the array, each triangle in exactly one leaf, every triangle and child
    /// box inside its node's box, leaf sizes and depth within their limits.
    pub fn validate(&self, mesh: &Mesh) -> Result<BvhStats, String> {
        let n = mesh.triangles.len();
        if self.triangles.len() != n {
            return Err(format!("{} slots for {n} triangles", self.triangles.len()));
        }
        let mut seen = vec![false; n];
        let mut stats = BvhStats {
            nodes: self.nodes.len(),
            leaves: 0,
            depth: 0,
            max_leaf_size: 0,
            sah_cost: 0.0,
        };
        let mut reached = vec![false; self.nodes.len()];
        let root_area = node_aabb(&self.nodes[0]).half_area().max(f32::MIN_POSITIVE);
        let mut cost = 0.0f64;
        let mut stack = vec![(0usize, 0usize)];
        while let Some((i, depth)) = stack.pop() {
            if reached[i] {
                return Err(format!("node {i} is reached twice"));
            }
            reached[i] = true;
            stats.depth = stats.depth.max(depth);
            let node = &self.nodes[i];
            let (lo, hi) = node.bounds();
            let rel = (node_aabb(node).half_area() / root_area) as f64;
            let inside = |p: Vec3| p.cmpge(lo).all() && p.cmple(hi).all();
            if node.is_leaf() {
                let (first, count) = (node.left_first as usize, node.count as usize);
                if count > MAX_LEAF {
                    return Err(format!("leaf {i} holds {count} triangles (most {MAX_LEAF})"));
                }
                if first + count > n {
                    return Err(format!("leaf {i} runs past the triangle list"));
                }
                for &t in &self.triangles[first..first + count] {
                    let t = t as usize;
                    if t >= n || std::mem::replace(&mut seen[t], true) {
                        return Err(format!("triangle {t} is missing or in two leaves"));
                    }
                    if !mesh.corners(t).iter().all(|&p| inside(p)) {
                        return Err(format!("triangle {t} sticks out of leaf {i}"));
                    }
                }
                stats.leaves += 1;
                stats.max_leaf_size = stats.max_leaf_size.max(count);
                cost += rel * count as f64;
            } else {
                let left = node.left_first as usize;
                if left <= i || left + 1 >= self.nodes.len() {
                    return Err(format!(
                        "node {i} has children at {left} (must follow it, within {})",
                        self.nodes.len()
                    ));
                }
                for c in [left, left + 1] {
                    let (clo, chi) = self.nodes[c].bounds();
                    if !(inside(clo) && inside(chi)) {
                        return Err(format!("child {c} is not inside node {i}"));
                    }
                }
                cost += rel * TRAVERSAL_COST as f64;
                stack.push((left, depth + 1));
                stack.push((left + 1, depth + 1));
            }
        }
        if stats.depth >= STACK_SIZE {
            return Err(format!(
                "depth {} does not fit a traversal stack of {STACK_SIZE}",
                stats.depth
            ));
        }
        if let Some(t) = seen.iter().position(|s| !s) {
            return Err(format!("triangle {t} is in no leaf"));
        }
        if let Some(i) = reached.iter().position(|r| !r) {
            return Err(format!("node {i} is unreachable"));
        }
        stats.sah_cost = (cost / n as f64) as f32;
        Ok(stats)
    }
}

fn node_aabb(node: &BvhNode) -> Aabb {
    let (lo, hi) = node.bounds();
    Aabb { lo, hi }
}

#[inline]
fn bin_of(c: f32, lo: f32, extent: f32) -> usize {
    if extent <= 0.0 {
        return 0;
    }
    (((c - lo) / extent * BINS as f32) as usize).min(BINS - 1)
}

/// The cheapest (axis, first right bin, SAH cost) split, if any axis has extent.
fn best_split(tris: &[u32], boxes: &[Aabb], centroids: &[Vec3], cbounds: &Aabb) -> Option<(usize, usize, f32)> {
    let mut best: Option<(usize, usize, f32)> = None;
    let parent_area = {
        let mut b = Aabb::EMPTY;
        tris.iter().for_each(|&t| b.grow(&boxes[t as usize]));
        b.half_area().max(f32::MIN_POSITIVE)
    };
    for axis in 0..3 {
        let (lo, extent) = (cbounds.lo[axis], cbounds.hi[axis] - cbounds.lo[axis]);
        if extent <= 0.0 {
            continue;
        }
        let mut bins = [(Aabb::EMPTY, 0usize); BINS];
        for &t in tris {
            let b = &mut bins[bin_of(centroids[t as usize][axis], lo, extent)];
            b.0.grow(&boxes[t as usize]);
            b.1 += 1;
        }
        // Sweep from the right to get suffix areas, then from the left.
        let mut right_area = [0f32; BINS];
        let mut right_count = [0usize; BINS];
        let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
        for i in (1..BINS).rev() {
            acc.grow(&bins[i].0);
            cnt += bins[i].1;
            right_area[i] = acc.half_area();
            right_count[i] = cnt;
        }
        let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
        for i in 1..BINS {
            acc.grow(&bins[i - 1].0);
            cnt += bins[i - 1].1;
            if cnt == 0 || right_count[i] == 0 {
                continue;
            }
            let cost =
                TRAVERSAL_COST + (acc.half_area() * cnt as f32 + right_area[i] * right_count[i] as f32) / parent_area;
            if best.is_none_or(|b| cost < b.2) {
                best = Some((axis, i, cost));
            }
        }
    }
    best
}
