//! A four-wide BVH for the CPU's queries, collapsed from the binary one ([`Bvh`]):
//! each node stores its (up to) four children's boxes as structures of arrays, so one
//! SIMD operation measures all four, and a traversal visits about half as many nodes
//! and loads one node where the binary tree loads two. Leaves are the binary tree's,
//! so the triangles' leaf slots (and everything stored per slot) are shared.

use glam::Vec4;

use super::bvh::Bvh;

/// A child slot's `count`: an empty slot.
pub const EMPTY: u32 = u32::MAX;

/// One node: four children's boxes (lane k is child k), and per child either an
/// interior node (`count == 0`, `child` its index), a leaf (`count` triangles from
/// slot `child`) or nothing ([`EMPTY`]; its box is empty, so no point is near it).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct Node4 {
    pub lo: [Vec4; 3],
    pub hi: [Vec4; 3],
    pub child: [u32; 4],
    pub count: [u32; 4],
}

#[derive(Clone, Debug)]
pub struct Bvh4 {
    /// The root first.
    pub nodes: Vec<Node4>,
}

/// Entries of a traversal stack: a four-wide tree is at most as deep as its binary
/// tree, and each visit pushes at most four.
pub const STACK4: usize = 4 * super::bvh::STACK_SIZE;

impl Bvh4 {
    /// Collapses a binary tree: each node takes the binary node's children and keeps
    /// opening its largest interior child (by surface area) until it has four.
    pub fn collapse(bvh: &Bvh) -> Bvh4 {
        let mut out = Bvh4 { nodes: Vec::new() };
        if bvh.nodes.is_empty() {
            return out;
        }
        out.build(bvh, 0, true);
        out
    }

    /// Builds the node for binary node `i` (its children, or itself when it is the
    /// root and a leaf), returning its index.
    fn build(&mut self, bvh: &Bvh, i: usize, root: bool) -> u32 {
        let node = &bvh.nodes[i];
        let mut kids: Vec<usize> = if node.is_leaf() {
            debug_assert!(root);
            vec![i]
        } else {
            vec![node.left_first as usize, node.left_first as usize + 1]
        };
        while kids.len() < 4 {
            let area = |k: usize| {
                let n = &bvh.nodes[k];
                let d = (glam::Vec3::from_array(n.max) - glam::Vec3::from_array(n.min)).max(glam::Vec3::ZERO);
                d.x * d.y + d.y * d.z + d.z * d.x
            };
            let Some(pos) = (0..kids.len())
                .filter(|&p| !bvh.nodes[kids[p]].is_leaf())
                .max_by(|&a, &b| area(kids[a]).total_cmp(&area(kids[b])))
            else {
                break;
            };
            let k = kids.remove(pos);
            let l = bvh.nodes[k].left_first as usize;
            kids.insert(pos, l + 1);
            kids.insert(pos, l);
        }
        let index = self.nodes.len();
        self.nodes.push(Node4 {
            lo: [Vec4::splat(f32::INFINITY); 3],
            hi: [Vec4::splat(f32::NEG_INFINITY); 3],
            child: [0; 4],
            count: [EMPTY; 4],
        });
        for (lane, &k) in kids.iter().enumerate() {
            let n = bvh.nodes[k];
            let (child, count) = if n.is_leaf() {
                (n.left_first, n.count)
            } else {
                (self.build(bvh, k, false), 0)
            };
            let node = &mut self.nodes[index];
            for axis in 0..3 {
                node.lo[axis][lane] = n.min[axis];
                node.hi[axis][lane] = n.max[axis];
            }
            node.child[lane] = child;
            node.count[lane] = count;
        }
        index as u32
    }
}

impl Node4 {
    /// Squared distances from `p` to the four children's boxes (infinite for empty
    /// slots).
    #[inline]
    pub fn distances_squared(&self, p: [f32; 3]) -> [f32; 4] {
        let mut d2 = Vec4::ZERO;
        for axis in 0..3 {
            let q = Vec4::splat(p[axis]);
            let d = (self.lo[axis] - q).max(q - self.hi[axis]).max(Vec4::ZERO);
            d2 += d * d;
        }
        // An empty slot's box is inverted: infinitely far.
        d2.to_array()
    }

    /// Child `lane`'s box.
    #[inline]
    pub fn bounds(&self, lane: usize) -> ([f32; 3], [f32; 3]) {
        (
            [self.lo[0][lane], self.lo[1][lane], self.lo[2][lane]],
            [self.hi[0][lane], self.hi[1][lane], self.hi[2][lane]],
        )
    }
}

/// The up to four lanes with a distance below `best`, nearest last (so that a stack
/// pops the nearest first).
#[inline]
pub fn order(d2: [f32; 4], best: f32) -> ([usize; 4], usize) {
    let mut lanes = [0usize; 4];
    let mut n = 0;
    for (lane, &d) in d2.iter().enumerate() {
        if d < best {
            lanes[n] = lane;
            n += 1;
        }
    }
    // Insertion sort, farthest first.
    for i in 1..n {
        let mut j = i;
        while j > 0 && d2[lanes[j - 1]] < d2[lanes[j]] {
            lanes.swap(j - 1, j);
            j -= 1;
        }
    }
    (lanes, n)
}

impl Bvh4 {
    /// Best-first traversal for nearest-thing queries: `bounds(node)` gives lower bounds
    /// of the squared distance to anything in each of a node's four children,
    /// `leaf(first, count, best)` tests a leaf's slots and returns the new best (squared);
    /// children not below the best are passed over, the nearest visited first. Returns
    /// the final best.
    #[inline]
    pub fn nearest(
        &self,
        mut best: f32,
        bounds: impl Fn(&Node4) -> [f32; 4],
        mut leaf: impl FnMut(u32, u32, f32) -> f32,
    ) -> f32 {
        if self.nodes.is_empty() {
            return best;
        }
        // Entries: (first, count, bound): count 0 an interior node, else a leaf.
        let mut stack = [(0u32, 0u32, 0f32); STACK4];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let (first, count, dist) = stack[top];
            if dist >= best {
                continue;
            }
            if count > 0 {
                best = leaf(first, count, best);
                continue;
            }
            let node = &self.nodes[first as usize];
            let d2 = bounds(node);
            let (lanes, n) = order(d2, best);
            for &lane in &lanes[..n] {
                stack[top] = (node.child[lane], node.count[lane], d2[lane]);
                top += 1;
            }
        }
        best
    }
}
