//! The scene caster's index of one fan of rays (a scan's beams): the fixed
//! primitives that a ray of the fan can reach, binned by bearing in the
//! fan's plane and sorted by their distance from its origin, so a beam
//! tests the few in its bearing's bin, nearest first, and stops at the
//! first whose distance is beyond its hit.
//!
//! A primitive is kept in every bin its bounding box covers when projected
//! onto the fan's plane: a ray of the fan that meets the primitive at `q`
//! runs, from the fan's origin, through `q` less its own origin's offset,
//! which lies in the box grown by the fan's origin spread, and its
//! projection onto the plane is a point of the projected box along the
//! ray's bearing. Bearings are pseudo-angles (a diamond angle: monotone in
//! the true angle, no trigonometry).

use nalgebra::{Point3, Vector2, Vector3};

use crate::caster::Fan;
use crate::scene_caster::bvh::{Aabb, Bvh};
use crate::scene_caster::prim::{Obb, Prim};

/// Bins over the full circle of bearings.
const BINS: usize = 1024;
/// Slack for rounding, metres (and in pseudo-angle units).
const SLACK: f64 = 1e-9;

/// One candidate of a bin: its distance from the fan's origin (less the
/// origin spread) and its key.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct Candidate {
    pub(crate) near_m: f64,
    pub(crate) key: u32,
}

/// The index of one fan.
#[derive(Clone, Debug, Default)]
pub(crate) struct FanIndex {
    fan: Option<Fan>,
    u: Vector3<f64>,
    v: Vector3<f64>,
    /// Bin `b`'s candidates are `candidates[offsets[b]..offsets[b + 1]]`.
    offsets: Vec<u32>,
    candidates: Vec<Candidate>,
    /// Keys culled from the hierarchy, and each one's near distance and bins.
    culled: Vec<u32>,
    spans: Vec<(Candidate, u32, u32)>,
    /// Each bin's next free slot while filling.
    fill: Vec<u32>,
}

/// The bins `first, first + 1, …` (`count` of them, wrapping round) as
/// at most two ranges.
fn bin_ranges(first: u32, count: u32) -> [std::ops::Range<usize>; 2] {
    let (first, count) = (first as usize, count as usize);
    let end = first + count;
    if end <= BINS {
        [first..end, 0..0]
    } else {
        [first..BINS, 0..end - BINS]
    }
}

/// A bearing's bin.
fn bin_of(pseudo: f64) -> usize {
    let b = (pseudo * (BINS as f64 / 4.0)).floor() as i64;
    b.rem_euclid(BINS as i64) as usize
}

/// The diamond angle of (x, y): 0 along +x, 1 along +y, 2, 3, up to 4,
/// monotone in the true angle, and `pseudo(−p) = pseudo(p) ± 2`.
fn pseudo_angle(p: &Vector2<f64>) -> f64 {
    let (x, y) = (p.x, p.y);
    let sum = x.abs() + y.abs();
    if sum == 0.0 {
        return 0.0;
    }
    match (y >= 0.0, x >= 0.0) {
        (true, true) => y / sum,
        (true, false) => 1.0 - x / sum,
        (false, false) => 2.0 - y / sum,
        (false, true) => 3.0 + x / sum,
    }
}

impl FanIndex {
    /// Indexes `fan` over the primitives `prims` held by `bvh`.
    pub(crate) fn prepare(&mut self, fan: &Fan, bvh: &Bvh, prims: &[Prim]) {
        self.fan = None;
        let n = fan.normal;
        let norm = n.norm();
        if !(norm > 0.0 && fan.origin_spread_m.is_finite() && fan.max_range_m.is_finite()) {
            return;
        }
        let n = n / norm;
        let u = n
            .cross(&Vector3::x())
            .try_normalize(0.1)
            .unwrap_or_else(|| n.cross(&Vector3::y()).normalize());
        self.u = u;
        self.v = n.cross(&u);
        let grow = fan.origin_spread_m + SLACK;
        // Half the thickness of the slab the fan's rays stay in.
        let slab = grow + fan.max_range_m * (fan.out_of_plane + SLACK);
        let reach = fan.max_range_m + grow;
        let o = fan.origin.coords;
        self.culled.clear();
        bvh.collect(|b| box_in_reach(b, &o, &n, slab, reach), &mut self.culled);
        self.spans.clear();
        for &key in &self.culled {
            let obb = prims[key as usize].obb();
            if let Some(span) = self.span(&obb, &fan.origin, &n, slab, reach, grow) {
                self.spans.push((
                    Candidate {
                        near_m: span.0,
                        key,
                    },
                    span.1,
                    span.2,
                ));
            }
        }
        // Near distances are ≥ 0, whose bits sort as the numbers do.
        self.spans
            .sort_unstable_by_key(|s| (s.0.near_m.to_bits(), s.0.key));
        self.fill_bins();
        self.fan = Some(*fan);
    }

    /// The primitive's near distance and its bins (first, count), or `None`
    /// when no ray of the fan reaches it.
    fn span(
        &self,
        obb: &Obb,
        origin: &Point3<f64>,
        n: &Vector3<f64>,
        slab: f64,
        reach: f64,
        grow: f64,
    ) -> Option<(f64, u32, u32)> {
        let c = obb.centre - origin.coords;
        let thickness: f64 = obb.axes.iter().map(|a| a.dot(n).abs()).sum();
        if c.dot(n).abs() > slab + thickness {
            return None;
        }
        let (lo, hi) = obb.aabb();
        let near = distance_to_box(&origin.coords, &lo, &hi) - grow;
        if near > reach {
            return None;
        }
        let flat = |w: &Vector3<f64>| Vector2::new(w.dot(&self.u), w.dot(&self.v));
        // The box grown by `grow` along its own axes holds the box ⊕ ball.
        let axes = obb
            .axes
            .map(|a| flat(&(a + a.try_normalize(0.0).unwrap_or_default() * grow)));
        let centre = flat(&c);
        let near = near.max(0.0) * (1.0 - SLACK);
        match bearing_span(&centre, &axes) {
            None => Some((near, 0, BINS as u32)),
            Some((from, to)) => {
                let first = (from * (BINS as f64 / 4.0)).floor();
                let last = (to * (BINS as f64 / 4.0)).floor();
                let count = ((last - first) as u32 + 1).min(BINS as u32);
                Some((near, bin_of(from) as u32, count))
            }
        }
    }

    fn fill_bins(&mut self) {
        self.offsets.clear();
        self.offsets.resize(BINS + 1, 0);
        for &(_, first, count) in &self.spans {
            for bins in bin_ranges(first, count) {
                self.offsets[bins.start + 1..bins.end + 1]
                    .iter_mut()
                    .for_each(|n| *n += 1);
            }
        }
        for b in 0..BINS {
            self.offsets[b + 1] += self.offsets[b];
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.offsets[..BINS]);
        self.candidates.clear();
        self.candidates.resize(
            self.offsets[BINS] as usize,
            Candidate {
                near_m: 0.0,
                key: 0,
            },
        );
        for &(candidate, first, count) in &self.spans {
            for bins in bin_ranges(first, count) {
                for slot in &mut self.fill[bins] {
                    self.candidates[*slot as usize] = candidate;
                    *slot += 1;
                }
            }
        }
    }

    /// The candidates for a cast, nearest first, when it is a ray of the
    /// prepared fan; `None` otherwise.
    pub(crate) fn candidates(
        &self,
        origin: &Point3<f64>,
        dir: &Vector3<f64>,
        max_range_m: f64,
    ) -> Option<&[Candidate]> {
        let fan = self.fan.as_ref()?;
        if !fan.holds(origin, dir, max_range_m) || (dir.norm_squared() - 1.0).abs() > 1e-9 {
            return None;
        }
        let b = bin_of(pseudo_angle(&Vector2::new(
            dir.dot(&self.u),
            dir.dot(&self.v),
        )));
        let (from, to) = (self.offsets[b] as usize, self.offsets[b + 1] as usize);
        Some(&self.candidates[from..to])
    }
}

/// Whether a hierarchy box can hold anything a fan's ray reaches: it
/// meets the slab and lies within reach of the origin.
fn box_in_reach(b: &Aabb, o: &Vector3<f64>, n: &Vector3<f64>, slab: f64, reach: f64) -> bool {
    let (c, h) = b.centre_half();
    let offset: f64 = (0..3).map(|i| (c[i] - o[i]) * n[i]).sum();
    let thickness: f64 = (0..3).map(|i| h[i] * n[i].abs()).sum();
    offset.abs() <= slab + thickness && distance_to_box(o, &b.lo, &b.hi) <= reach
}

fn distance_to_box(p: &Vector3<f64>, lo: &[f64; 3], hi: &[f64; 3]) -> f64 {
    (0..3)
        .map(|i| (lo[i] - p[i]).max(p[i] - hi[i]).max(0.0).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The bearings (pseudo-angles `from ≤ to`, `to − from < 2`) that the
/// parallelogram-sum (zonotope) `centre + Σ sᵢ·axesᵢ`, |sᵢ| ≤ 1, covers as
/// seen from the origin; `None` when the origin is inside it (or nearly),
/// so every bearing does.
fn bearing_span(centre: &Vector2<f64>, axes: &[Vector2<f64>; 3]) -> Option<(f64, f64)> {
    // Each edge of a 2-D zonotope runs along one of its generators: the
    // origin is outside iff it is beyond the support along some edge normal.
    let outside = axes.iter().any(|g| {
        let m = Vector2::new(-g.y, g.x);
        let support: f64 = axes.iter().map(|a| m.dot(a).abs()).sum();
        m.norm() > 0.0 && m.dot(centre).abs() > support * (1.0 + 1e-6) + SLACK * m.norm()
    });
    if !outside {
        return None;
    }
    let mid = pseudo_angle(centre);
    let (mut from, mut to) = (0.0f64, 0.0f64);
    for corner in 0..8 {
        let sign = |k: usize| if corner >> k & 1 == 1 { 1.0 } else { -1.0 };
        let p = centre + axes[0] * sign(0) + axes[1] * sign(1) + axes[2] * sign(2);
        let mut diff = pseudo_angle(&p) - mid;
        if diff > 2.0 {
            diff -= 4.0;
        } else if diff < -2.0 {
            diff += 4.0;
        }
        from = from.min(diff);
        to = to.max(diff);
    }
    Some((mid + from - SLACK, mid + to + SLACK))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pseudo_angles_grow_with_the_angle() {
        let mut last = -1.0;
        for i in 0..360 {
            let a = f64::from(i).to_radians();
            let p = pseudo_angle(&Vector2::new(a.cos(), a.sin()));
            assert!(p > last && (0.0..4.0).contains(&p), "{i}: {p}");
            last = p;
        }
    }

    #[test]
    fn a_box_ahead_covers_the_bearings_towards_it_only() {
        let axes = [
            Vector2::new(0.5, 0.0),
            Vector2::new(0.0, 0.5),
            Vector2::zeros(),
        ];
        let (from, to) = bearing_span(&Vector2::new(5.0, 0.0), &axes).unwrap();
        let wrap = |p: f64| if p > 2.0 { p - 4.0 } else { p };
        for deg in [-5.0f64, 0.0, 5.0] {
            let r = deg.to_radians();
            let p = wrap(pseudo_angle(&Vector2::new(r.cos(), r.sin())));
            assert!(from <= p && p <= to, "{deg}: {p} not in {from}..{to}");
        }
        let r = 10f64.to_radians();
        assert!(pseudo_angle(&Vector2::new(r.cos(), r.sin())) > to);
        assert!(bearing_span(&Vector2::new(0.2, 0.0), &axes).is_none());
    }
}
