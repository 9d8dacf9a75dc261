//! Ray traversal of obvhs's compressed wide BVH on pre-decoded nodes.
//!
//! obvhs builds the BVH (a CWBVH: eight children per node, child boxes
//! quantised outward to an 8-bit grid of the node). Its own ray traversal
//! converts 48 of those 8-bit values to `f32` at every node visit and zeroes
//! a 256-byte stack per ray, which together cost more than the exact
//! primitive tests of a small scene. Here each node's grid values are
//! converted once, at build time (exactly: every `u8` is an `f32`), and the
//! traversal below is obvhs 0.4's `traverse!` loop with its
//! `intersect_ray_simd` slab test, operation for operation in the same
//! `f32` arithmetic and order. The hit masks, and so the culling and the
//! visiting order, are therefore obvhs's own; the conservativeness argument
//! of `traversal_frame.rs` (which is written against obvhs's node test and its `1e-4`
//! minimum entry distance) applies unchanged.

use glam::{Vec3A, Vec4};
use obvhs::cwbvh::{node::CwBvhNode, CwBvh};

/// obvhs's minimum entry distance of every child box (its crate-private
/// `EPSILON`, independent of the ray's `tmin`); the frame's box margin is
/// sized against it.
const MIN_ENTRY: f32 = 1e-4;

/// Stack capacity for a BVH of at most that many node levels. The stack
/// holds at most one child group per level above the current node, i.e.
/// `levels − 1` entries. Small enough that zeroing it per ray is a few
/// stores.
const SHALLOW_STACK: usize = 8;

/// Stack capacity for deeper BVHs (at most that many levels).
const DEEP_STACK: usize = 64;

thread_local! {
    /// The stack for BVHs deeper than [`DEEP_STACK`] levels (degenerate
    /// input: obvhs builds 143 levels for 1000 coincident triangles),
    /// grown once per thread to the deepest tree seen.
    static HUGE_STACK: std::cell::RefCell<Vec<(u32, u32)>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// A traversal ray in the local `f32` frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ray {
    origin: Vec3A,
    inv_dir: Vec3A,
    /// Boxes entered beyond this local distance are culled; a closest-hit
    /// query lowers it as hits are found.
    pub(crate) tmax: f32,
    /// Per axis, whether the direction is negative (its near plane is the
    /// box's max).
    neg: [bool; 3],
    /// obvhs's child-order code of the ray octant (`ray_get_octant_inv4`).
    oct_inv4: u32,
}

impl Ray {
    /// A ray from `origin` with the finite reciprocal direction `inv_dir`.
    /// Its signs stand for the direction's (as in obvhs, a zero direction
    /// component counts as positive): they pick the near planes and the
    /// child order.
    #[inline(always)]
    pub(crate) fn new(origin: Vec3A, inv_dir: Vec3A, tmax: f32) -> Ray {
        let neg = [inv_dir.x < 0.0, inv_dir.y < 0.0, inv_dir.z < 0.0];
        Ray {
            origin,
            inv_dir,
            tmax,
            neg,
            oct_inv4: (if neg[0] { 0 } else { 0x0404_0404 })
                | (if neg[1] { 0 } else { 0x0202_0202 })
                | (if neg[2] { 0 } else { 0x0101_0101 }),
        }
    }
}

/// A CWBVH node with its child boxes decoded to `f32` grid coordinates.
#[derive(Clone, Debug)]
struct Node {
    /// Child box planes in the node's grid units: `planes[axis][max][half]`
    /// holds the min (`max` = 0) or max planes of children `4·half..4·half+4`.
    planes: [[[Vec4; 2]; 2]; 3],
    /// Grid origin (the node box's min corner).
    p: Vec3A,
    /// Grid step per axis (a power of two).
    extent: Vec3A,
    /// obvhs's child meta bytes as one word, and what of them does not
    /// depend on the ray (see `CwBvhNode::get_child_and_index_bits`).
    meta8: u64,
    inner_mask8: u64,
    child_bits8: u64,
    imask: u32,
    child_base: u32,
    prim_base: u32,
}

impl Node {
    fn new(n: &CwBvhNode) -> Node {
        let q = |v: &[u8; 8]| {
            let f = v.map(f32::from);
            [Vec4::from_slice(&f[..4]), Vec4::from_slice(&f[4..])]
        };
        let extent = |e: u8| f32::from_bits(u32::from(e) << 23);
        let meta8 = u64::from_le_bytes(n.child_meta);
        // Inner children carry 24..32 in their meta byte (bits 0b11000 both
        // set); leaves never do.
        let is_inner8 = (meta8 & (meta8 << 1)) & 0x1010_1010_1010_1010;
        Node {
            planes: [
                [q(&n.child_min_x), q(&n.child_max_x)],
                [q(&n.child_min_y), q(&n.child_max_y)],
                [q(&n.child_min_z), q(&n.child_max_z)],
            ],
            p: Vec3A::from(n.p),
            extent: Vec3A::new(extent(n.e[0]), extent(n.e[1]), extent(n.e[2])),
            meta8,
            inner_mask8: (is_inner8 >> 4) * 0xff,
            child_bits8: (meta8 >> 5) & 0x0707_0707_0707_0707,
            imask: u32::from(n.imask),
            child_base: n.child_base_idx,
            prim_base: n.primitive_base_idx,
        }
    }

    /// obvhs's node hit mask: internal children hit in the high byte (bit
    /// 24 + traversal slot), leaf primitives hit in the low 24 bits.
    #[inline(always)]
    fn hits(&self, ray: &Ray) -> u32 {
        let adj_inv = self.extent * ray.inv_dir;
        let adj_origin = (self.p - ray.origin) * ray.inv_dir;
        // The near plane of an axis is its max for a negative direction.
        let near = |a: usize| usize::from(ray.neg[a]);
        let far = |a: usize| usize::from(!ray.neg[a]);
        let [px, py, pz] = &self.planes;
        let (ix, iy, iz) = (
            Vec4::splat(adj_inv.x),
            Vec4::splat(adj_inv.y),
            Vec4::splat(adj_inv.z),
        );
        let (ox, oy, oz) = (
            Vec4::splat(adj_origin.x),
            Vec4::splat(adj_origin.y),
            Vec4::splat(adj_origin.z),
        );
        let mut mask = 0;
        for half in 0..2 {
            let tmin_x = px[near(0)][half] * ix + ox;
            let tmax_x = px[far(0)][half] * ix + ox;
            let tmin_y = py[near(1)][half] * iy + oy;
            let tmax_y = py[far(1)][half] * iy + oy;
            let tmin_z = pz[near(2)][half] * iz + oz;
            let tmax_z = pz[far(2)][half] * iz + oz;
            let tmin = tmin_x.max(tmin_y.max(tmin_z)).max(Vec4::splat(MIN_ENTRY));
            let tmax = tmax_x.min(tmax_y.min(tmax_z)).min(Vec4::splat(ray.tmax));
            mask |= tmin.cmple(tmax).bitmask() << (4 * half);
        }
        let oct_inv8 = u64::from(ray.oct_inv4) * 0x1_0000_0001;
        let bit_index8 = (self.meta8 ^ (oct_inv8 & self.inner_mask8)) & 0x1f1f_1f1f_1f1f_1f1f;
        let mut hit = 0;
        while mask != 0 {
            let shift = 8 * mask.trailing_zeros();
            mask &= mask - 1;
            let bits = (self.child_bits8 >> shift) as u32 & 0xff;
            hit |= bits << ((bit_index8 >> shift) as u32 & 0xff);
        }
        hit
    }
}

/// The decoded BVH.
#[derive(Clone, Debug)]
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    /// Node levels, counting the root: the traversal stack needs at most
    /// `levels − 1` entries.
    levels: usize,
}

impl Bvh {
    /// Decodes `bvh`.
    pub(crate) fn new(bvh: &CwBvh) -> Bvh {
        Bvh {
            nodes: bvh.nodes.iter().map(Node::new).collect(),
            levels: levels(bvh),
        }
    }

    /// Calls `visit` with the ray and the leaf-order index (into obvhs's
    /// `primitive_indices`) of every primitive whose box the ray enters
    /// within `ray.tmax`, which `visit` may lower; stops early when `visit`
    /// returns true.
    #[inline(always)]
    pub(crate) fn traverse(&self, ray: &mut Ray, mut visit: impl FnMut(&mut Ray, usize) -> bool) {
        if self.levels <= SHALLOW_STACK {
            self.traverse_with(ray, &mut [(0, 0); SHALLOW_STACK], &mut visit);
        } else if self.levels <= DEEP_STACK {
            self.traverse_with(ray, &mut [(0, 0); DEEP_STACK], &mut visit);
        } else {
            HUGE_STACK.with(|stack| {
                let mut stack = stack.borrow_mut();
                if stack.len() < self.levels {
                    stack.resize(self.levels, (0, 0));
                }
                self.traverse_with(ray, &mut stack, &mut visit);
            });
        }
    }

    /// [`Bvh::traverse`] with a stack of at least `levels − 1` entries:
    /// obvhs's `traverse!` loop.
    /// Groups are `(base index, bit mask)`: node groups have child slots in
    /// the high byte, primitive groups primitive offsets in the low 24 bits.
    #[inline(always)]
    fn traverse_with(
        &self,
        ray: &mut Ray,
        stack: &mut [(u32, u32)],
        mut visit: impl FnMut(&mut Ray, usize) -> bool,
    ) {
        if self.nodes.is_empty() {
            return;
        }
        let mut len = 0;
        // The root, as a group of one inner child.
        let mut nodes = (0u32, 0x8000_0000u32);
        let mut prims = (0u32, 0u32);
        loop {
            while prims.1 != 0 {
                let i = 31 - prims.1.leading_zeros();
                prims.1 &= !(1 << i);
                if visit(ray, (prims.0 + i) as usize) {
                    return;
                }
            }
            if nodes.1 & 0xff00_0000 != 0 {
                let group = nodes.1;
                let bit = 31 - group.leading_zeros();
                nodes.1 &= !(1 << bit);
                if nodes.1 & 0xff00_0000 != 0 {
                    stack[len] = nodes;
                    len += 1;
                }
                let slot = (bit - 24) ^ (ray.oct_inv4 & 0xff);
                let relative = (group & !(u32::MAX << slot)).count_ones();
                let node = &self.nodes[(nodes.0 + relative) as usize];
                let hits = node.hits(ray);
                nodes = (node.child_base, (hits & 0xff00_0000) | node.imask);
                prims = (node.prim_base, hits & 0x00ff_ffff);
            } else {
                nodes = (0, 0);
            }
            if prims.1 == 0 && nodes.1 & 0xff00_0000 == 0 {
                if len == 0 {
                    return;
                }
                len -= 1;
                nodes = stack[len];
            }
        }
    }
}

/// Number of node levels of `bvh`, counting the root.
fn levels(bvh: &CwBvh) -> usize {
    let mut deepest = 0;
    let mut todo = vec![(0usize, 1usize)];
    while let Some((i, level)) = todo.pop() {
        let Some(node) = bvh.nodes.get(i) else {
            continue;
        };
        deepest = deepest.max(level);
        let base = node.child_base_idx as usize;
        let internal = node.imask.count_ones() as usize;
        todo.extend((base..base + internal).map(|c| (c, level + 1)));
    }
    deepest
}

#[cfg(test)]
mod tests {
    use super::*;
    use obvhs::{aabb::Aabb, cwbvh::builder::build_cwbvh, ray::Ray as ObvhsRay, BvhBuildParams};
    use std::time::Duration;

    /// A small deterministic generator of values in `[0, 1)`.
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f32 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 40) as f32 / (1u64 << 24) as f32
        }
        fn vec(&mut self, lo: f32, hi: f32) -> Vec3A {
            Vec3A::new(self.next(), self.next(), self.next()) * (hi - lo) + Vec3A::splat(lo)
        }
    }

    /// The decoded traversal visits exactly the primitives obvhs's own
    /// traversal visits, in the same order, for a BVH several levels deep
    /// and rays with zero, negative and positive direction components.
    #[test]
    fn matches_obvhs_traversal() {
        let mut rng = Lcg(7);
        let aabbs: Vec<Aabb> = (0..2000)
            .map(|_| {
                let c = rng.vec(-400.0, 400.0);
                let h = rng.vec(0.1, 60.0);
                Aabb::new(c - h, c + h)
            })
            .collect();
        let cw = build_cwbvh(
            &aabbs,
            BvhBuildParams::medium_build(),
            &mut Duration::default(),
        );
        let bvh = Bvh::new(&cw);
        assert!(levels(&cw) > 2, "the test needs a deep tree");
        let mut visited = 0;
        for k in 0..2000 {
            let origin = rng.vec(-450.0, 450.0);
            let mut dir = rng.vec(-1.0, 1.0).normalize();
            if k % 7 == 0 {
                dir.y = 0.0;
            }
            let inv = Vec3A::select(dir.cmpeq(Vec3A::ZERO), Vec3A::splat(1e30), dir.recip());
            let tmax = if k % 3 == 0 { f32::INFINITY } else { 300.0 };
            let theirs_ray = ObvhsRay {
                origin,
                direction: dir,
                inv_direction: inv,
                tmin: 0.0,
                tmax,
            };
            let mut theirs = Vec::new();
            cw.ray_traverse_anyhit(theirs_ray, |_, id| theirs.push(id));
            let mut ours = Vec::new();
            bvh.traverse(&mut Ray::new(origin, inv, tmax), |_, id| {
                ours.push(id);
                false
            });
            assert_eq!(ours, theirs, "ray {k}");
            visited += ours.len();
        }
        assert!(visited > 10_000, "only {visited} visits");
    }
}
