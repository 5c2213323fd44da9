//! A bounding volume hierarchy over the scene's fixed primitives: f64 boxes
//! in one flat array (depth first: an inner node's first child follows it),
//! split where the surface-area heuristic says (a full sweep over the sorted
//! centres on each axis), walked front to back.

/// An axis-aligned box.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct Aabb {
    pub(crate) lo: [f64; 3],
    pub(crate) hi: [f64; 3],
}

impl Aabb {
    pub(crate) const EMPTY: Aabb = Aabb {
        lo: [f64::INFINITY; 3],
        hi: [f64::NEG_INFINITY; 3],
    };

    /// Grown by `margin` on every side.
    pub(crate) fn padded(lo: [f64; 3], hi: [f64; 3], margin: f64) -> Aabb {
        Aabb {
            lo: lo.map(|v| v - margin),
            hi: hi.map(|v| v + margin),
        }
    }

    pub(crate) fn grow(&mut self, other: &Aabb) {
        for i in 0..3 {
            self.lo[i] = self.lo[i].min(other.lo[i]);
            self.hi[i] = self.hi[i].max(other.hi[i]);
        }
    }

    /// Half the surface area (0 when empty).
    fn area(&self) -> f64 {
        let e: [f64; 3] = std::array::from_fn(|i| (self.hi[i] - self.lo[i]).max(0.0));
        e[0] * e[1] + e[1] * e[2] + e[2] * e[0]
    }

    fn centre(&self, axis: usize) -> f64 {
        (self.lo[axis] + self.hi[axis]) / 2.0
    }

    /// The centre and half extents.
    pub(crate) fn centre_half(&self) -> ([f64; 3], [f64; 3]) {
        (
            std::array::from_fn(|i| self.centre(i)),
            std::array::from_fn(|i| (self.hi[i] - self.lo[i]) / 2.0),
        )
    }
}

/// A ray prepared for box tests: origin and reciprocal direction.
#[derive(Copy, Clone, Debug)]
pub(crate) struct RayBox {
    o: [f64; 3],
    inv: [f64; 3],
}

impl RayBox {
    pub(crate) fn new(o: [f64; 3], d: [f64; 3]) -> RayBox {
        RayBox {
            o,
            inv: d.map(|v| 1.0 / v),
        }
    }

    /// Where the ray enters `b` within `[0, limit]`, if it does. An axis the
    /// ray runs along from a face (0 · ∞) gives NaN, which `min`/`max` pass over.
    fn entry(&self, b: &Aabb, limit: f64) -> Option<f64> {
        let (mut t0, mut t1) = (0.0f64, limit);
        for i in 0..3 {
            let a = (b.lo[i] - self.o[i]) * self.inv[i];
            let c = (b.hi[i] - self.o[i]) * self.inv[i];
            t0 = t0.max(a.min(c));
            t1 = t1.min(a.max(c));
        }
        (t0 <= t1).then_some(t0)
    }
}

impl RayBox {
    /// Whether the ray enters `b` within `[0, limit]`.
    pub(crate) fn reaches(&self, b: &Aabb, limit: f64) -> bool {
        self.entry(b, limit).is_some()
    }
}

#[derive(Copy, Clone, Debug)]
struct Node {
    bounds: Aabb,
    /// A leaf's first item, an inner node's second child.
    index: u32,
    /// A leaf's item count; 0 for an inner node.
    count: u32,
}

/// The hierarchy: nodes and the items (primitive keys) in leaf order.
#[derive(Clone, Debug, Default)]
pub(crate) struct Bvh {
    nodes: Vec<Node>,
    items: Vec<u32>,
}

/// Leaves hold at most this many items.
const MAX_LEAF: usize = 4;
/// Below this depth every node may split (the walk's stack is twice as deep).
const MAX_DEPTH: usize = 40;
/// The cost of a box test relative to a primitive's.
const TRAVERSAL_COST: f64 = 0.5;

impl Bvh {
    /// The hierarchy over `boxes`, item `k` being `boxes[k]`.
    pub(crate) fn build(boxes: &[Aabb]) -> Bvh {
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * boxes.len()),
            items: (0..boxes.len() as u32).collect(),
        };
        if !boxes.is_empty() {
            let mut items = std::mem::take(&mut bvh.items);
            bvh.build_node(boxes, &mut items, 0, 0);
            bvh.items = items;
        }
        bvh
    }

    fn build_node(&mut self, boxes: &[Aabb], items: &mut [u32], first: usize, depth: usize) {
        let mut bounds = Aabb::EMPTY;
        items.iter().for_each(|&k| bounds.grow(&boxes[k as usize]));
        let at = self.nodes.len();
        self.nodes.push(Node {
            bounds,
            index: first as u32,
            count: items.len() as u32,
        });
        let split = if depth < MAX_DEPTH {
            sah_split(boxes, items, &bounds)
        } else {
            None
        };
        if let Some(mid) = split {
            let (left, right) = items.split_at_mut(mid);
            self.build_node(boxes, left, first, depth + 1);
            self.nodes[at].index = self.nodes.len() as u32;
            self.nodes[at].count = 0;
            self.build_node(boxes, right, first + mid, depth + 1);
        }
    }

    /// Walks the leaves the ray reaches, nearer boxes first: `visit(item,
    /// limit)` tests one item and returns the new limit (the nearest hit so
    /// far); boxes entered beyond it are skipped.
    pub(crate) fn walk(
        &self,
        ray: &RayBox,
        mut limit: f64,
        mut visit: impl FnMut(u32, f64) -> f64,
    ) {
        let mut stack = [(0u32, 0.0f64); 2 * MAX_DEPTH + 2];
        let mut top = 0;
        if let Some(t) = self.nodes.first().and_then(|n| ray.entry(&n.bounds, limit)) {
            stack[0] = (0, t);
            top = 1;
        }
        while top > 0 {
            top -= 1;
            let (at, t) = stack[top];
            if t > limit {
                continue;
            }
            let node = &self.nodes[at as usize];
            if node.count > 0 {
                let first = node.index as usize;
                for &item in &self.items[first..first + node.count as usize] {
                    limit = visit(item, limit);
                }
                continue;
            }
            let children = [at + 1, node.index];
            let entries = children.map(|c| ray.entry(&self.nodes[c as usize].bounds, limit));
            // Push the farther child first so the nearer one is popped next.
            let order = match entries {
                [Some(a), Some(b)] if b < a => [1, 0],
                _ => [0, 1],
            };
            for i in order.into_iter().rev() {
                if let Some(t) = entries[i] {
                    stack[top] = (children[i], t);
                    top += 1;
                }
            }
        }
    }

    /// Every item in a leaf whose box (and every box above it) `keep`
    /// accepts, appended to `out`.
    pub(crate) fn collect(&self, keep: impl Fn(&Aabb) -> bool, out: &mut Vec<u32>) {
        let mut stack = [0u32; 2 * MAX_DEPTH + 2];
        let mut top = usize::from(!self.nodes.is_empty());
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if !keep(&node.bounds) {
                continue;
            }
            if node.count > 0 {
                let first = node.index as usize;
                out.extend_from_slice(&self.items[first..first + node.count as usize]);
            } else {
                stack[top] += 1;
                stack[top + 1] = node.index;
                top += 2;
            }
        }
    }
}

/// Where to split `items` (sorted along the chosen axis on return), or
/// `None` to keep them as a leaf: the cheapest split by the surface-area
/// heuristic over every axis, unless a leaf is cheaper and small enough.
fn sah_split(boxes: &[Aabb], items: &mut [u32], bounds: &Aabb) -> Option<usize> {
    let n = items.len();
    if n < 2 {
        return None;
    }
    let mut best: Option<(f64, usize, usize)> = None;
    let mut right_area = vec![0.0; n];
    for axis in 0..3 {
        sort_along(boxes, items, axis);
        let mut acc = Aabb::EMPTY;
        for i in (1..n).rev() {
            acc.grow(&boxes[items[i] as usize]);
            right_area[i] = acc.area();
        }
        let mut acc = Aabb::EMPTY;
        for i in 1..n {
            acc.grow(&boxes[items[i - 1] as usize]);
            let cost = acc.area() * i as f64 + right_area[i] * (n - i) as f64;
            if best.is_none_or(|b| cost < b.0) {
                best = Some((cost, axis, i));
            }
        }
    }
    let (cost, axis, mid) = best?;
    let area = bounds.area().max(f64::MIN_POSITIVE);
    let split_cost = TRAVERSAL_COST + cost / area;
    if n <= MAX_LEAF && split_cost >= n as f64 {
        return None;
    }
    sort_along(boxes, items, axis);
    Some(mid)
}

fn sort_along(boxes: &[Aabb], items: &mut [u32], axis: usize) {
    items.sort_by(|&a, &b| {
        boxes[a as usize]
            .centre(axis)
            .total_cmp(&boxes[b as usize].centre(axis))
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit_box(x: f64) -> Aabb {
        Aabb {
            lo: [x, 0.0, 0.0],
            hi: [x + 1.0, 1.0, 1.0],
        }
    }

    #[test]
    fn a_walk_meets_the_nearest_box_first_and_prunes_beyond_it() {
        let boxes: Vec<Aabb> = (0..50).map(|i| unit_box(2.0 * f64::from(i))).collect();
        let bvh = Bvh::build(&boxes);
        let ray = RayBox::new([-1.0, 0.5, 0.5], [1.0, 0.0, 0.0]);
        let mut visited = Vec::new();
        bvh.walk(&ray, 1000.0, |k, limit| {
            visited.push(k);
            let t = boxes[k as usize].lo[0] + 1.0;
            t.min(limit)
        });
        assert_eq!(visited.first(), Some(&0));
        assert!(visited.len() <= MAX_LEAF * 2, "{visited:?}");
        let mut all = Vec::new();
        bvh.collect(|_| true, &mut all);
        all.sort_unstable();
        assert_eq!(all, (0..50).collect::<Vec<u32>>());
    }
}
