//! Localisation along a hallway against an a priori map: the scans' wall
//! points registered on the prior's walls, correcting the odometry's drift.
//!
//! The [`Localiser`] keeps a *correction*, the pose of the odometry frame in
//! the prior's frame (world ← odometry; identity at the start). Per scan,
//! in this order:
//!
//! 1. [`Localiser::observe`] the raw scan (its `motion` in the odometry
//!    frame). Each echoing beam ends at a point of the odometry frame (its
//!    own pose `scan.motion.pose_at(beam.t_s)`, the mount tilted by
//!    `scan.attitude` when the scan carries one, as the mapper does); the
//!    points between [`LocaliserConfig::min_wall_height_m`] and
//!    [`LocaliserConfig::max_wall_height_m`] above the floor are walls, not
//!    floor, and are kept. Once [`LocaliserConfig::period_s`] of scans has
//!    gathered, they are registered on the prior with the current
//!    correction as the guess, the correction is updated when the match is
//!    good enough, and the points are dropped.
//! 2. [`Localiser::correct`] the scan: the correction composed onto its
//!    motion's two poses, so the scan is in the prior's frame.
//! 3. Integrate the corrected scan in the mapper: it maps in the prior's
//!    frame.
//!
//! # The likelihood field
//!
//! [`LikelihoodField`] holds, for every pixel of the prior, the distance
//! from its centre to the nearest face of the occupied pixels: from a free
//! (or unknown) pixel, the distance to the nearest occupied pixel's centre
//! less half a pixel; from an occupied pixel, the distance to the nearest
//! pixel that is not, less half a pixel, negative. The distances between
//! centres are an exact Euclidean distance transform (Felzenszwalb and
//! Huttenlocher's two passes of lower envelopes of parabolas: linear in
//! the pixels, two of them per field: about 0.1 s for a 60 m × 20 m
//! plan at 5 cm at the test profile's opt-level 1 on a busy machine); the distance to a face so found is exact
//! for faces along the pixel grid and within a fraction of a pixel for
//! others. A world point's signed distance is interpolated bilinearly
//! between the four pixel centres around it, and scored `exp(−d² / 2σ²)`
//! through a table at 0.25 mm steps, 0 from the cap on (and off the map).
//!
//! So a point on a wall's face scores 1, and the score falls off on both
//! sides of it: inside a thick wall too. Scoring the distance to the
//! occupied pixels' *centres* instead puts a face half a pixel down the
//! slope, where two facing walls' gains and losses cancel to first order
//! (a heading error is then hardly seen) and a face seen from one side
//! pulls the points half a pixel into it. The distance is what is
//! interpolated, not the score: interpolated scores make the sum over two
//! facing walls flat across a pixel.
//!
//! # The matcher
//!
//! [`LikelihoodField::register`] is a correlative search. The points are
//! taken to the world by the guess, and turned about their centroid and
//! shifted: every yaw of a coarse grid (the points turned once per yaw)
//! with every shift of a coarse grid, then a fine grid around the best
//! coarse candidate, 0.6 of a coarse step each way. A candidate's value is the
//! mean score of its points, less a small penalty for its distance from
//! the guess ([`SearchWindow::guess_weight`] at the window's edge): where
//! the score is flat (a straight wall's direction), the candidate nearest
//! the guess wins, so a ridge never makes the correction jump along it,
//! while a peak that many points make moves by a fraction of a
//! millimetre, and one that few make (the sides of a doorway's recess,
//! alone in saying where along the hallway the points lie) by a few.
//!
//! # Limitations
//!
//! - A long straight featureless hallway constrains only the lateral
//!   position and the heading: the position along it stays where odometry
//!   puts it until a doorway, a recess or a corner comes into view.
//! - The plan is only as good as its pixels: a face at a slant to the
//!   pixel grid is a staircase, its distance known to a fraction of a
//!   pixel; a wall one pixel thin has its faces at the pixel's edges.
//! - The search window ([`SearchWindow::xy_m`], [`SearchWindow::yaw_rad`])
//!   bounds the error that can be corrected in one match: odometry that
//!   drifts more than that within [`LocaliserConfig::period_s`], or a
//!   vehicle that starts elsewhere than the correction says, is not
//!   found (there is no global search).
//! - The floor is taken to be level at z = 0 (the vehicle's climb, which
//!   the mapper tracks from the attitude, is not): on a ramp the height
//!   band of the wall points is off by the climb.
//! - Cost: a match evaluates 9 yaws × 13² shifts coarse and 7 × 7² fine,
//!   1 864 candidates, each a bilinear lookup and a table lookup per
//!   point: 1.1 million lookups with the default 600 points, 30–45 ms
//!   at the test profile's opt-level 1 on a busy two-core machine.
//!   Building the field is two distance transforms of the plan (17 bytes
//!   a pixel while it is built, 4 bytes a pixel kept).
//! - The correction changes once a match, so it lags odometry's drift by
//!   up to a period: with a heading drift of 0.4°/s the heading was off
//!   by up to 0.24° in the drive test, the position by up to 1 cm.
//! - Things not on the prior (people, furniture) lower the mean score,
//!   and those within [`LocaliserConfig::max_distance_m`] of a wall pull
//!   the match a little; the acceptance floor
//!   ([`LocaliserConfig::min_score`]) rejects a match where most points
//!   are not on its walls.

use scan::{Beam, Mount, Pose2, Scan};

use crate::prior::PriorMap;
use crate::transform::SensorRig;

/// Table steps of the score of a distance, metres.
const SCORE_TABLE_STEP_M: f64 = 0.000_25;

/// The fine grid spans this many coarse steps either way of the best
/// coarse candidate: that lies within half a step of the peak.
const FINE_SPAN: f64 = 0.6;

/// The most steps either side of the centre of one search axis: a window
/// given in steps far finer than its extent is searched only this far.
const MAX_STEPS: i32 = 100;

/// The most wall points gathered between two matches: a source whose
/// clock stands still never reaches the period, and must not fill memory.
const MAX_GATHERED: usize = 100_000;

/// A squared distance for "no occupied pixel", finite so that the
/// transform's arithmetic never meets ∞ − ∞.
const FAR: f64 = 1e12;

/// For every pixel of a prior, how likely a wall point there is: the
/// distance to the nearest face of the occupied pixels, scored
/// `exp(−d² / 2σ²)`. Built once per prior; see the [module](self).
#[derive(Clone)]
pub struct LikelihoodField {
    /// Pixels along the image's x (columns), as the prior's.
    width: usize,
    /// Pixels along the image's y (rows), as the prior's.
    height: usize,
    /// The side of a pixel, metres.
    resolution_m: f64,
    /// The world pose of the image's lower-left corner.
    origin: Pose2,
    /// The signed distance of each pixel centre to the nearest face of the
    /// occupied pixels (negative inside them), metres, within ± the cap;
    /// `(width + 2) × (height + 2)` with a border at the cap, rows from
    /// the lowest y up.
    distance_m: Vec<f32>,
    /// The score of distances in [`SCORE_TABLE_STEP_M`] steps, up to the
    /// cap; 0 at and beyond it.
    table: Vec<f32>,
    /// The padded image coordinates a sample must lie below, (u, v).
    limits: (f64, f64),
}

impl std::fmt::Debug for LikelihoodField {
    /// The field's extent, not its pixels.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LikelihoodField")
            .field("width", &self.width)
            .field("height", &self.height)
            .field("resolution_m", &self.resolution_m)
            .field("origin", &self.origin)
            .finish_non_exhaustive()
    }
}

impl LikelihoodField {
    /// The field of `prior` with a score of width `sigma_m`, counting
    /// distances up to `max_distance_m` (0 beyond). A prior without pixels,
    /// with a resolution that is not a positive number, or a `sigma_m` or
    /// `max_distance_m` that is not, gives a field that scores 0
    /// everywhere.
    pub fn new(prior: &PriorMap, sigma_m: f64, max_distance_m: f64) -> LikelihoodField {
        let usable = prior.width > 0
            && prior.height > 0
            && prior.resolution_m > 0.0
            && prior.resolution_m.is_finite()
            && prior.origin.iter().all(|v| v.is_finite())
            && sigma_m > 0.0
            && sigma_m.is_finite()
            && max_distance_m > 0.0
            && max_distance_m.is_finite();
        if !usable {
            return LikelihoodField::empty();
        }
        let (w, h, res) = (prior.width, prior.height, prior.resolution_m);
        let occupied: Vec<bool> = (0..h)
            .flat_map(|up| (0..w).map(move |col| (col, h - 1 - up)))
            .map(|(col, row)| prior.pixel_occupied(col, row))
            .collect();
        let to_occupied = distance_transform(w, h, |col, up| occupied[up * w + col]);
        let to_free = distance_transform(w, h, |col, up| !occupied[up * w + col]);
        let cap = max_distance_m as f32;
        let mut distance_m = vec![cap; (w + 2) * (h + 2)];
        for up in 0..h {
            for col in 0..w {
                let i = up * w + col;
                // A face lies half a pixel from the centres either side of it.
                let d = if to_occupied[i] == 0.0 {
                    0.5 * res - to_free[i].sqrt() * res
                } else {
                    to_occupied[i].sqrt() * res - 0.5 * res
                };
                distance_m[(up + 1) * (w + 2) + col + 1] = (d as f32).clamp(-cap, cap);
            }
        }
        let [ox, oy, yaw] = prior.origin;
        LikelihoodField {
            width: w,
            height: h,
            resolution_m: res,
            origin: Pose2::new(ox, oy, yaw),
            distance_m,
            table: score_table(sigma_m, max_distance_m),
            limits: ((w + 1) as f64, (h + 1) as f64),
        }
    }

    /// A field that scores 0 everywhere.
    fn empty() -> LikelihoodField {
        LikelihoodField {
            width: 0,
            height: 0,
            resolution_m: 1.0,
            origin: Pose2::default(),
            distance_m: vec![0.0; 4],
            table: vec![0.0],
            limits: (0.0, 0.0),
        }
    }

    /// True when the field scores 0 everywhere (no prior to match against).
    pub fn is_empty(&self) -> bool {
        self.width == 0 || self.height == 0
    }

    /// The score (0..=1) of a wall point at world (x, y): 1 on a face of
    /// the occupied pixels, `exp(−d² / 2σ²)` at a distance d from the
    /// nearest (either side), 0 off the map and from the cap on.
    pub fn score_at(&self, x: f64, y: f64) -> f64 {
        let (u, v) = self.image_coordinates(x, y);
        f64::from(self.sample(u, v))
    }

    /// World (x, y) in pixel units of the image, pixel centres at whole
    /// numbers (column, row from the lowest y).
    fn image_coordinates(&self, x: f64, y: f64) -> (f64, f64) {
        let (lx, ly) = self.origin.inverse().transform_point(x, y);
        (lx / self.resolution_m - 0.5, ly / self.resolution_m - 0.5)
    }

    /// The score at image coordinates (u, v) ([`Self::image_coordinates`]).
    #[inline(always)]
    fn sample(&self, u: f64, v: f64) -> f32 {
        // Padded coordinates: pixel (i, j) sits at (i + 1, j + 1), and
        // truncation is the floor (no libm call).
        let (pu, pv) = (u + 1.0, v + 1.0);
        let inside = pu >= 0.0 && pv >= 0.0 && pu < self.limits.0 && pv < self.limits.1;
        if !inside {
            return 0.0;
        }
        let (iu, iv) = (pu as usize, pv as usize);
        let (a, b) = ((pu - iu as f64) as f32, (pv - iv as f64) as f32);
        let stride = self.width + 2;
        let at = iv * stride + iu;
        let d = &self.distance_m;
        let low = d[at] + (d[at + 1] - d[at]) * a;
        let high = d[at + stride] + (d[at + stride + 1] - d[at + stride]) * a;
        let distance = (low + (high - low) * b).abs();
        let step = (distance * (1.0 / SCORE_TABLE_STEP_M as f32) + 0.5) as usize;
        self.table.get(step).copied().unwrap_or(0.0)
    }

    /// The correction (world ← odometry) that best lays `points` (in the
    /// odometry frame) on the field's walls, searched within `window`
    /// around `guess`. Points that are not finite are left out; with none
    /// left, a guess that is not finite or an empty field, the guess comes
    /// back with a score of 0.
    pub fn register(
        &self,
        points: &[[f64; 2]],
        guess: Pose2,
        window: &SearchWindow,
    ) -> Registration {
        let world: Vec<[f64; 2]> = points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
            .map(|p| {
                let (x, y) = guess.transform_point(p[0], p[1]);
                [x, y]
            })
            .collect();
        let unmatched = Registration {
            correction: guess,
            score: 0.0,
            guess_score: 0.0,
            points: world.len(),
        };
        if world.is_empty() || !guess.is_finite() || self.is_empty() {
            return unmatched;
        }
        let search = Search::new(self, &world, window);
        let guess_score = search.mean_score(&search.turned(0.0), 0.0, 0.0);
        let coarse = search.best(
            Candidate::GUESS,
            (window.xy_m, window.yaw_rad),
            (window.coarse_xy_m, window.coarse_yaw_rad),
        );
        let fine = search.best(
            coarse,
            (
                FINE_SPAN * window.coarse_xy_m,
                FINE_SPAN * window.coarse_yaw_rad,
            ),
            (window.fine_xy_m, window.fine_yaw_rad),
        );
        let correction = search.correction(&fine, &guess);
        if !correction.is_finite() {
            return unmatched;
        }
        Registration {
            correction,
            score: fine.score,
            guess_score,
            points: world.len(),
        }
    }
}

/// `exp(−d² / 2σ²)` for d in [`SCORE_TABLE_STEP_M`] steps below the cap
/// or 10σ, whichever is less (beyond 10σ the score is below 10⁻²¹); the
/// last entry 0.
fn score_table(sigma_m: f64, max_distance_m: f64) -> Vec<f32> {
    let extent = max_distance_m.min(10.0 * sigma_m);
    let steps = (extent / SCORE_TABLE_STEP_M).round() as usize;
    let mut table: Vec<f32> = (0..steps)
        .map(|i| {
            let d = i as f64 * SCORE_TABLE_STEP_M;
            (-d * d / (2.0 * sigma_m * sigma_m)).exp() as f32
        })
        .collect();
    table.push(0.0);
    table
}

/// The squared distance, in pixels, from each pixel (`up * w + col`, rows
/// from the lowest y) to the nearest pixel for which `occupied(col, up)`;
/// [`FAR`] or more where there is none. Exact: columns, then rows, each a
/// 1D lower envelope of parabolas (Felzenszwalb and Huttenlocher).
fn distance_transform(w: usize, h: usize, occupied: impl Fn(usize, usize) -> bool) -> Vec<f64> {
    let mut grid = vec![FAR; w * h];
    for up in 0..h {
        for col in 0..w {
            if occupied(col, up) {
                grid[up * w + col] = 0.0;
            }
        }
    }
    let mut line = Envelope::new(w.max(h));
    let mut column = vec![0.0; h];
    for col in 0..w {
        for (up, c) in column.iter_mut().enumerate() {
            *c = grid[up * w + col];
        }
        line.transform(&mut column);
        for (up, c) in column.iter().enumerate() {
            grid[up * w + col] = *c;
        }
    }
    for row in grid.chunks_exact_mut(w) {
        line.transform(row);
    }
    grid
}

/// Scratch space of a 1D squared distance transform.
struct Envelope {
    /// The parabolas of the lower envelope: their vertices.
    vertex: Vec<usize>,
    /// Where each parabola of the envelope takes over from the previous.
    from: Vec<f64>,
    /// The input, kept while the output overwrites it.
    input: Vec<f64>,
}

impl Envelope {
    fn new(n: usize) -> Envelope {
        Envelope {
            vertex: vec![0; n],
            from: vec![0.0; n + 1],
            input: vec![0.0; n],
        }
    }

    /// `f[q] ← min over p of (q − p)² + f[p]`, in place.
    fn transform(&mut self, f: &mut [f64]) {
        let n = f.len();
        if n == 0 {
            return;
        }
        self.input[..n].copy_from_slice(f);
        let (input, vertex, from) = (&self.input, &mut self.vertex, &mut self.from);
        let meet = |q: usize, p: usize| {
            let (qf, pf) = (q as f64, p as f64);
            ((input[q] + qf * qf) - (input[p] + pf * pf)) / (2.0 * (qf - pf))
        };
        let mut k = 0;
        vertex[0] = 0;
        from[0] = f64::NEG_INFINITY;
        from[1] = f64::INFINITY;
        for q in 1..n {
            let mut s = meet(q, vertex[k]);
            while s <= from[k] {
                k -= 1;
                s = meet(q, vertex[k]);
            }
            k += 1;
            vertex[k] = q;
            from[k] = s;
            from[k + 1] = f64::INFINITY;
        }
        k = 0;
        for (q, out) in f.iter_mut().enumerate() {
            while from[k + 1] < q as f64 {
                k += 1;
            }
            let p = vertex[k];
            let d = q as f64 - p as f64;
            *out = d * d + input[p];
        }
    }
}

/// Where and how finely [`LikelihoodField::register`] searches, about the
/// guess (turns about the points' centroid).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct SearchWindow {
    /// The largest shift either way in x and in y, metres.
    pub xy_m: f64,
    /// The largest turn either way, radians.
    pub yaw_rad: f64,
    /// The coarse grid's shift step, metres.
    pub coarse_xy_m: f64,
    /// The coarse grid's turn step, radians.
    pub coarse_yaw_rad: f64,
    /// The fine grid's shift step, metres.
    pub fine_xy_m: f64,
    /// The fine grid's turn step, radians.
    pub fine_yaw_rad: f64,
    /// The penalty on a candidate's mean score at the window's edge; it
    /// grows with the square of the distance from the guess.
    pub guess_weight: f64,
}

impl Default for SearchWindow {
    /// ±0.3 m and ±2°: several times what a wheeled robot's odometry drifts
    /// in the quarter second between matches, while a wall 0.6 m away stays
    /// out of reach. Coarse steps of 5 cm (a plan's pixel, and σ) and 0.5°
    /// (4 cm at 4.5 m, the far end of the wall points): the coarse grid
    /// cannot step over a peak. Fine steps of 1 cm and 0.1°. A penalty of
    /// 1 % of a perfect score at the window's edge: enough to settle a
    /// flat ridge on the guess, far too little to move a peak.
    fn default() -> SearchWindow {
        SearchWindow {
            xy_m: 0.3,
            yaw_rad: 2f64.to_radians(),
            coarse_xy_m: 0.05,
            coarse_yaw_rad: 0.5f64.to_radians(),
            fine_xy_m: 0.01,
            fine_yaw_rad: 0.1f64.to_radians(),
            guess_weight: 0.01,
        }
    }
}

/// What [`LikelihoodField::register`] found.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Registration {
    /// The best correction (world ← odometry).
    pub correction: Pose2,
    /// The mean score (0..=1) of the points under it.
    pub score: f64,
    /// The mean score of the points under the guess.
    pub guess_score: f64,
    /// The points matched.
    pub points: usize,
}

/// A turn about the centroid and a shift, relative to the guess, and its
/// mean score.
#[derive(Copy, Clone, Debug)]
struct Candidate {
    dx: f64,
    dy: f64,
    dyaw: f64,
    score: f64,
}

impl Candidate {
    const GUESS: Candidate = Candidate {
        dx: 0.0,
        dy: 0.0,
        dyaw: 0.0,
        score: 0.0,
    };
}

/// One registration's points and field, prepared.
struct Search<'a> {
    field: &'a LikelihoodField,
    window: &'a SearchWindow,
    /// The points' centroid in the world (under the guess).
    centroid: [f64; 2],
    /// The points about the centroid.
    relative: Vec<[f64; 2]>,
}

impl<'a> Search<'a> {
    fn new(field: &'a LikelihoodField, world: &[[f64; 2]], window: &'a SearchWindow) -> Search<'a> {
        let n = world.len() as f64;
        let sum = world
            .iter()
            .fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
        let centroid = [sum[0] / n, sum[1] / n];
        let relative = world
            .iter()
            .map(|p| [p[0] - centroid[0], p[1] - centroid[1]])
            .collect();
        Search {
            field,
            window,
            centroid,
            relative,
        }
    }

    /// The points turned by `dyaw` about the centroid, back in place, in
    /// the field's image coordinates.
    fn turned(&self, dyaw: f64) -> Vec<[f64; 2]> {
        let (s, c) = dyaw.sin_cos();
        self.relative
            .iter()
            .map(|p| {
                let x = self.centroid[0] + c * p[0] - s * p[1];
                let y = self.centroid[1] + s * p[0] + c * p[1];
                let (u, v) = self.field.image_coordinates(x, y);
                [u, v]
            })
            .collect()
    }

    /// The mean score of turned points shifted by (dx, dy) in the world.
    fn mean_score(&self, turned: &[[f64; 2]], dx: f64, dy: f64) -> f64 {
        let field = self.field;
        let (s, c) = field.origin.yaw.sin_cos();
        let (du, dv) = (
            (c * dx + s * dy) / field.resolution_m,
            (-s * dx + c * dy) / field.resolution_m,
        );
        let total: f64 = turned
            .iter()
            .map(|p| f64::from(field.sample(p[0] + du, p[1] + dv)))
            .sum();
        total / turned.len() as f64
    }

    /// The penalty of a candidate for its distance from the guess.
    fn penalty(&self, dx: f64, dy: f64, dyaw: f64) -> f64 {
        let w = self.window;
        let xy = if w.xy_m > 0.0 {
            (dx * dx + dy * dy) / (w.xy_m * w.xy_m)
        } else {
            0.0
        };
        let yaw = if w.yaw_rad > 0.0 {
            dyaw * dyaw / (w.yaw_rad * w.yaw_rad)
        } else {
            0.0
        };
        let weight = if w.guess_weight.is_finite() {
            w.guess_weight.max(0.0)
        } else {
            0.0
        };
        weight * (xy + yaw)
    }

    /// The best candidate (by mean score less the penalty) on the grid of
    /// `steps` within `half` of `centre` and within the window.
    fn best(&self, centre: Candidate, half: (f64, f64), steps: (f64, f64)) -> Candidate {
        let (nxy, nyaw) = (step_count(half.0, steps.0), step_count(half.1, steps.1));
        let w = self.window;
        let mut best: Option<(f64, Candidate)> = None;
        for k in -nyaw..=nyaw {
            let dyaw = centre.dyaw + f64::from(k) * steps.1;
            if dyaw.abs() > w.yaw_rad + 1e-12 {
                continue;
            }
            let turned = self.turned(dyaw);
            for i in -nxy..=nxy {
                let dx = centre.dx + f64::from(i) * steps.0;
                if dx.abs() > w.xy_m + 1e-12 {
                    continue;
                }
                for j in -nxy..=nxy {
                    let dy = centre.dy + f64::from(j) * steps.0;
                    if dy.abs() > w.xy_m + 1e-12 {
                        continue;
                    }
                    let score = self.mean_score(&turned, dx, dy);
                    let value = score - self.penalty(dx, dy, dyaw);
                    if best.is_none_or(|(v, _)| value > v) {
                        best = Some((
                            value,
                            Candidate {
                                dx,
                                dy,
                                dyaw,
                                score,
                            },
                        ));
                    }
                }
            }
        }
        best.map_or(centre, |(_, c)| c)
    }

    /// The correction of a candidate: turn about the centroid, shift, after
    /// the guess.
    fn correction(&self, c: &Candidate, guess: &Pose2) -> Pose2 {
        let [cx, cy] = self.centroid;
        Pose2::new(cx + c.dx, cy + c.dy, c.dyaw)
            .compose(&Pose2::new(-cx, -cy, 0.0))
            .compose(guess)
    }
}

/// Steps either side of the centre on an axis of half-width `half` and
/// step `step`: 0 when either is not a positive number.
fn step_count(half: f64, step: f64) -> i32 {
    if !(half > 0.0 && step > 0.0 && half.is_finite() && step.is_finite()) {
        return 0;
    }
    ((half / step).round() as i32).clamp(0, MAX_STEPS)
}

/// How the [`Localiser`] gathers points and judges a match.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct LocaliserConfig {
    /// Match once this much time of scans has gathered, seconds.
    pub period_s: f64,
    /// Wall points end at least this high above the floor, metres.
    pub min_wall_height_m: f64,
    /// Wall points end at most this high above the floor, metres.
    pub max_wall_height_m: f64,
    /// Ranges beyond this are left out, metres.
    pub max_range_m: f64,
    /// Fewer wall points than this make no match.
    pub min_points: usize,
    /// At most this many points (evenly spread over those gathered) are
    /// matched.
    pub max_points: usize,
    /// The likelihood field's σ, metres.
    pub sigma_m: f64,
    /// The likelihood field's cap on distances, metres.
    pub max_distance_m: f64,
    /// The search.
    pub window: SearchWindow,
    /// A match is accepted only when its mean score is at least this.
    pub min_score: f64,
    /// ... and beats the guess's mean score by at least this.
    pub margin: f64,
}

impl Default for LocaliserConfig {
    /// - `period_s` 0.25: about nine scans of the LMS 200 (26.64 ms each),
    ///   some 3 000 wall points in a hallway; odometry drifts little in
    ///   that time, and the match costs a small share of it.
    /// - Wall points 0.15 m to 1.8 m up: above the floor's returns and
    ///   skirting boards, below what a plan's walls may not reach (door
    ///   lintels, ceilings). The plan's walls are walls at those heights.
    /// - `max_range_m` 8: the LMS 200's range in its mm mode; a point far
    ///   away moves most with an error of heading.
    /// - `min_points` 100: fewer is a scan that saw little wall (open
    ///   space, a blocked view), easily matched to the wrong place.
    /// - `max_points` 600: the matcher's cost grows with the points; 600
    ///   spread over 4 m of wall either side constrain it as well as all.
    /// - `sigma_m` 0.05 and `max_distance_m` 0.3: σ of a plan's pixel (the
    ///   plan's and the range's errors are a few cm), wide enough for the
    ///   5 cm coarse grid not to step over a peak; the field is 0 from 6σ.
    /// - `min_score` 0.4: a point on a face scores 1, one 5 cm off it
    ///   0.61: below 0.4, most points are off the plan's walls.
    /// - `margin` 0.0001: the match must be better than the guess, not
    ///   equal to it within rounding; tiny, because a heading error of
    ///   0.1° costs a hallway's points a thousandth of score or less (a
    ///   margin of 0.0005 left the drive test's heading 0.33° behind, not
    ///   0.24°), and the search's penalty already keeps flat directions at
    ///   the guess.
    fn default() -> LocaliserConfig {
        LocaliserConfig {
            period_s: 0.25,
            min_wall_height_m: 0.15,
            max_wall_height_m: 1.8,
            max_range_m: 8.0,
            min_points: 100,
            max_points: 600,
            sigma_m: 0.05,
            max_distance_m: 0.3,
            window: SearchWindow::default(),
            min_score: 0.4,
            margin: 0.0001,
        }
    }
}

/// What became of a match.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The correction is now the match's.
    Accepted,
    /// The match was not good enough; the correction stays.
    Rejected,
    /// Too few wall points to match; the correction stays.
    TooFewPoints,
}

/// One match of the [`Localiser`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MatchResult {
    /// What became of it.
    pub outcome: Outcome,
    /// The wall points gathered for it (before spreading them out to
    /// [`LocaliserConfig::max_points`]).
    pub gathered: usize,
    /// The registration, unless there were too few points.
    pub registration: Option<Registration>,
}

/// Localisation against an a priori map: keeps the correction (world ←
/// odometry) that lays the scans' walls on the prior's. See the
/// [module](self) for the order of use.
#[derive(Clone, Debug)]
pub struct Localiser {
    field: LikelihoodField,
    rig: SensorRig,
    config: LocaliserConfig,
    correction: Pose2,
    /// Wall points in the odometry frame since the last match.
    points: Vec<[f64; 2]>,
    /// The time of the first scan since the last match.
    since_s: Option<f64>,
}

impl Localiser {
    /// A localiser against `prior` for a scanner on `mount`; the
    /// correction starts at identity (odometry starts in the prior's
    /// frame).
    pub fn new(prior: &PriorMap, mount: Mount, config: LocaliserConfig) -> Localiser {
        Localiser {
            field: LikelihoodField::new(prior, config.sigma_m, config.max_distance_m),
            rig: SensorRig::new(&mount),
            config,
            correction: Pose2::default(),
            points: Vec::new(),
            since_s: None,
        }
    }

    /// The correction: the odometry frame's pose in the prior's frame.
    pub fn correction(&self) -> Pose2 {
        self.correction
    }

    /// The configuration.
    pub fn config(&self) -> &LocaliserConfig {
        &self.config
    }

    /// Takes a raw scan (its motion in the odometry frame): gathers its
    /// wall points, and once [`LocaliserConfig::period_s`] of scans has
    /// gathered, matches them and says what became of it. A scan whose
    /// time is not finite is ignored; one whose time lies before the
    /// gathered scans' starts the gathering afresh. At most 100 000
    /// points are gathered between matches (a clock that stands still).
    pub fn observe(&mut self, scan: &Scan) -> Option<MatchResult> {
        if !scan.t_s.is_finite() {
            return None;
        }
        let since = match self.since_s {
            Some(t) if t <= scan.t_s => t,
            _ => {
                self.points.clear();
                scan.t_s
            }
        };
        self.since_s = Some(since);
        self.gather(scan);
        let last_s = scan
            .beams
            .iter()
            .map(|b| b.t_s)
            .filter(|t| t.is_finite())
            .fold(scan.t_s, f64::max);
        if last_s - since < self.config.period_s {
            return None;
        }
        let result = self.match_gathered();
        self.points.clear();
        self.since_s = None;
        Some(result)
    }

    /// Puts `scan` in the prior's frame: the correction composed onto its
    /// motion's poses (world = correction ∘ odometry).
    pub fn correct(&self, scan: &mut Scan) {
        for end in [&mut scan.motion.start, &mut scan.motion.end] {
            end.pose = self.correction.compose(&end.pose);
        }
    }

    /// Adds the wall points of `scan`'s beams, in the odometry frame.
    fn gather(&mut self, scan: &Scan) {
        let rig = match scan.attitude.filter(|a| a.is_finite()) {
            Some(attitude) => self.rig.tilted_by(&attitude),
            None => self.rig,
        };
        let points = scan
            .beams
            .iter()
            .filter_map(|beam| wall_point(&self.config, &rig, scan, beam));
        let room = MAX_GATHERED.saturating_sub(self.points.len());
        self.points.extend(points.take(room));
    }

    /// Matches the gathered points with the correction as the guess, and
    /// takes the match when it is good enough.
    fn match_gathered(&mut self) -> MatchResult {
        let gathered = self.points.len();
        if gathered < self.config.min_points.max(1) {
            return MatchResult {
                outcome: Outcome::TooFewPoints,
                gathered,
                registration: None,
            };
        }
        let stride = gathered.div_ceil(self.config.max_points.max(1));
        let spread: Vec<[f64; 2]> = self.points.iter().step_by(stride).copied().collect();
        let registration = self
            .field
            .register(&spread, self.correction, &self.config.window);
        let good = registration.correction.is_finite()
            && registration.score >= self.config.min_score
            && registration.score >= registration.guess_score + self.config.margin;
        if good {
            self.correction = registration.correction;
        }
        MatchResult {
            outcome: if good {
                Outcome::Accepted
            } else {
                Outcome::Rejected
            },
            gathered,
            registration: Some(registration),
        }
    }
}

/// Where `beam` of `scan` ends in the odometry frame, when it echoed from
/// a wall's height.
fn wall_point(
    config: &LocaliserConfig,
    rig: &SensorRig,
    scan: &Scan,
    beam: &Beam,
) -> Option<[f64; 2]> {
    let range = beam.reading.range_m()?;
    let usable = range > 0.0
        && range <= config.max_range_m
        && beam.t_s.is_finite()
        && beam.angle_rad.is_finite();
    if !usable {
        return None;
    }
    let pose = scan.motion.pose_at(beam.t_s);
    if !pose.is_finite() {
        return None;
    }
    let p = rig.ray(&pose, beam.angle_rad).point_at(range);
    let wall = p.z >= config.min_wall_height_m && p.z <= config.max_wall_height_m;
    (wall && p.x.is_finite() && p.y.is_finite()).then_some([p.x, p.y])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GridImage, plan_pixel};

    /// A plan rectangle: its corner with the lowest x and y, and the highest.
    type Rect = ([f64; 2], [f64; 2]);

    /// A prior of `res` pixels over [x0, x1] × [y0, y1], occupied where a
    /// pixel's centre lies inside one of `walls`.
    fn prior_of(walls: &[Rect], (x0, y0): (f64, f64), (x1, y1): (f64, f64), res: f64) -> PriorMap {
        let width = ((x1 - x0) / res).round() as usize;
        let height = ((y1 - y0) / res).round() as usize;
        let mut image = GridImage {
            width,
            height,
            pixels: Vec::with_capacity(width * height),
            resolution_m: res,
            origin_m: [x0, y0],
        };
        for row in 0..height {
            for col in 0..width {
                let (x, y) = image.pixel_centre(col, row);
                let inside = walls
                    .iter()
                    .any(|(lo, hi)| (lo[0]..hi[0]).contains(&x) && (lo[1]..hi[1]).contains(&y));
                image.pixels.push(plan_pixel(true, inside));
            }
        }
        PriorMap::from_image(&image)
    }

    fn gaussian(d: f64, sigma: f64) -> f64 {
        (-d * d / (2.0 * sigma * sigma)).exp()
    }

    #[test]
    fn one_occupied_pixel_scores_its_distance() {
        // 41 × 41 pixels of 5 cm; the middle one's centre at the origin,
        // its faces at ±2.5 cm.
        let prior = prior_of(
            &[([-0.01, -0.01], [0.01, 0.01])],
            (-1.025, -1.025),
            (1.025, 1.025),
            0.05,
        );
        let (sigma, cap) = (0.1, 0.3);
        let field = LikelihoodField::new(&prior, sigma, cap);
        let close = |x: f64, y: f64, d: f64| {
            let (got, want) = (field.score_at(x, y), gaussian(d, sigma));
            assert!(
                (got - want).abs() < 2e-3,
                "({x}, {y}): {got} against {want}"
            );
        };
        // On a face, and half a pixel inside it (the centre).
        close(0.025, 0.0, 0.0);
        close(0.0, -0.025, 0.0);
        close(0.0, 0.0, 0.025);
        // Pixel centres three to the right (12.5 cm from the face), and
        // three right and four up (25 cm between centres, 22.5 cm by the
        // field; 21.5 cm from the pixel's corner: within half a pixel).
        close(0.15, 0.0, 0.125);
        close(-0.15, 0.2, 0.225);
        // Between two centres along a row: 5 and 10 cm from the face.
        close(0.075, 0.0, 0.05);
        close(0.0, -0.1, 0.075);
        // Beyond the cap (0.3 m from the face: the pixel centres 0.35 m
        // and more from the pixel), and off the map.
        assert_eq!(field.score_at(0.4, 0.0), 0.0);
        assert_eq!(field.score_at(0.0, -0.45), 0.0);
        assert_eq!(field.score_at(1.2, 0.0), 0.0);
        assert_eq!(field.score_at(-3.0, 7.0), 0.0);
        assert_eq!(field.score_at(f64::NAN, 0.0), 0.0);
    }

    #[test]
    fn the_distance_transform_is_exact_at_every_pixel() {
        // Scattered occupied pixels on 30 × 20: the transform against the
        // nearest occupied pixel found by looking at all of them.
        let (w, h) = (30, 20);
        let occupied = |col: usize, up: usize| {
            (col * 7 + up * 13).is_multiple_of(41) || (col == 29 && up == 0)
        };
        let squared = distance_transform(w, h, occupied);
        for up in 0..h {
            for col in 0..w {
                let mut best = f64::INFINITY;
                for j in 0..h {
                    for i in 0..w {
                        if occupied(i, j) {
                            let (di, dj) = (i as f64 - col as f64, j as f64 - up as f64);
                            best = best.min(di * di + dj * dj);
                        }
                    }
                }
                assert_eq!(squared[up * w + col], best, "pixel ({col}, {up})");
            }
        }
        // No occupied pixel: everything is far.
        assert!(
            distance_transform(4, 3, |_, _| false)
                .iter()
                .all(|&d| d >= FAR)
        );
    }

    #[test]
    fn an_empty_prior_scores_nothing() {
        let image = GridImage {
            width: 0,
            height: 0,
            pixels: vec![],
            resolution_m: 0.05,
            origin_m: [0.0, 0.0],
        };
        let field = LikelihoodField::new(&PriorMap::from_image(&image), 0.05, 0.3);
        assert!(field.is_empty());
        assert_eq!(field.score_at(0.0, 0.0), 0.0);
        let guess = Pose2::new(1.0, 2.0, 0.1);
        let r = field.register(&[[0.0, 0.0], [1.0, 1.0]], guess, &SearchWindow::default());
        assert_eq!(r.correction, guess);
        assert_eq!((r.score, r.guess_score, r.points), (0.0, 0.0, 2));
    }

    /// A corridor 2.4 m wide along x, walls 0.2 m thick (y = ±1.2 m), and
    /// on the left a recess 1 m wide and 0.3 m deep at x = −0.5..0.5.
    fn recessed_corridor() -> Vec<Rect> {
        vec![
            ([-6.0, -1.4], [6.0, -1.2]),
            ([-6.0, 1.2], [-0.5, 1.7]),
            ([0.5, 1.2], [6.0, 1.7]),
            ([-0.5, 1.5], [0.5, 1.7]),
        ]
    }

    /// Points every 2 cm on the faces of [`recessed_corridor`] over
    /// x = −4..4 (the recess's back and sides too when `recess`).
    fn corridor_points(recess: bool) -> Vec<[f64; 2]> {
        let mut points = Vec::new();
        for i in 0..=400 {
            let x = -4.0 + i as f64 * 0.02;
            points.push([x, -1.2]);
            let left = if recess && x.abs() < 0.5 { 1.5 } else { 1.2 };
            points.push([x, left]);
        }
        if recess {
            for j in 1..15 {
                let y = 1.2 + j as f64 * 0.02;
                points.push([-0.5, y]);
                points.push([0.5, y]);
            }
        }
        points
    }

    /// `points` taken from the world to an odometry frame that `truth`
    /// (world ← odometry) takes back.
    fn seen_from(truth: &Pose2, points: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let inverse = truth.inverse();
        points
            .iter()
            .map(|p| {
                let (x, y) = inverse.transform_point(p[0], p[1]);
                [x, y]
            })
            .collect()
    }

    #[test]
    fn a_known_offset_is_recovered_to_a_fine_step() {
        let prior = prior_of(&recessed_corridor(), (-7.0, -2.0), (7.0, 2.0), 0.05);
        let field = LikelihoodField::new(&prior, 0.05, 0.3);
        let truth = Pose2::new(0.12, -0.08, 1.2f64.to_radians());
        let odometry = seen_from(&truth, &corridor_points(true));
        let window = SearchWindow::default();
        // Points that are not finite are left out.
        let mut with_nans = odometry.clone();
        with_nans.extend([[f64::NAN, 0.0], [1.0, f64::INFINITY]]);
        let started = std::time::Instant::now();
        let r = field.register(&with_nans, Pose2::default(), &window);
        eprintln!(
            "a match of {} points: {:?}, {:?}, score {:.3} (guess {:.3})",
            r.points,
            started.elapsed(),
            r.correction,
            r.score,
            r.guess_score
        );
        let c = r.correction;
        assert!((c.x - truth.x).abs() <= window.fine_xy_m, "{c:?}");
        assert!((c.y - truth.y).abs() <= window.fine_xy_m, "{c:?}");
        assert!((c.yaw - truth.yaw).abs() <= window.fine_yaw_rad, "{c:?}");
        // Every point on a face: a perfect score.
        assert!(r.score > 0.95 && r.guess_score < 0.7, "{r:?}");
        assert_eq!(r.points, odometry.len());
        // A guess that is not finite comes back unmatched.
        let lost = Pose2::new(f64::NAN, 0.0, 0.0);
        let r = field.register(&odometry, lost, &window);
        assert!(r.correction.x.is_nan() && r.score == 0.0, "{r:?}");
    }

    #[test]
    fn a_straight_corridor_leaves_the_along_track_shift_at_the_guess() {
        let walls = [([-6.0, -1.4], [6.0, -1.2]), ([-6.0, 1.2], [6.0, 1.4])];
        let prior = prior_of(&walls, (-7.0, -2.0), (7.0, 2.0), 0.05);
        let field = LikelihoodField::new(&prior, 0.05, 0.3);
        // Odometry 9 cm to the right of the truth and turned 1.5° left; the
        // guess says it is also 0.25 m behind (which no wall can deny).
        let world = corridor_points(false);
        let truth = Pose2::new(0.0, 0.09, -1.5f64.to_radians());
        let odometry = seen_from(&truth, &world);
        let guess = Pose2::new(0.25, 0.0, 0.0);
        let window = SearchWindow::default();
        let r = field.register(&odometry, guess, &window);
        let c = r.correction;
        assert!((c.yaw - truth.yaw).abs() <= window.fine_yaw_rad, "{c:?}");
        let mean_x = |pose: &Pose2| {
            let sum: f64 = odometry
                .iter()
                .map(|p| pose.transform_point(p[0], p[1]).0)
                .sum();
            sum / odometry.len() as f64
        };
        assert!((mean_x(&c) - mean_x(&guess)).abs() < 1e-9, "{c:?}");
        for (o, w) in odometry.iter().zip(&world) {
            let (_, y) = c.transform_point(o[0], o[1]);
            assert!((y - w[1]).abs() < 0.015, "{o:?} → {y} against {w:?}");
        }
    }

    use crate::synth::{RangeNoise, Scene, SceneBox};
    use scan::{Attitude, Motion, Reading, StampedPose, Units, Variant};

    const VARIANT: Variant = Variant::FOV180_RES05;

    fn mount() -> Mount {
        Mount::from_tilt_height_deg(12.0, 1.1).unwrap()
    }

    /// The wall segments along x from `x0` to `x1` with `gaps` left open.
    fn between(x0: f64, x1: f64, gaps: &[f64]) -> Vec<(f64, f64)> {
        let mut segments = Vec::new();
        let mut from = x0;
        for &g in gaps {
            segments.push((from, g));
            from = g + 1.0;
        }
        segments.push((from, x1));
        segments
    }

    /// A hallway 2.4 m wide along +x from x = −2 to 30, walls 2.5 m high,
    /// with recesses 1 m wide and 0.3 m deep every 6 m on either side, 3 m
    /// apart: wherever the vehicle is, a recess's far side lies within the
    /// 4.4 m of wall the tilted scan line sees ahead.
    fn recessed_hallway() -> Vec<Rect> {
        let left = [4.0, 10.0, 16.0, 22.0];
        let right = [7.0, 13.0, 19.0, 25.0];
        let mut walls = Vec::new();
        for (gaps, sign) in [(&left[..], 1.0f64), (&right[..], -1.0)] {
            let (near, far) = (1.2 * sign, 1.7 * sign);
            for (a, b) in between(-2.0, 30.0, gaps) {
                walls.push(([a, near.min(far)], [b, near.max(far)]));
            }
            for &g in gaps {
                let back = 1.5 * sign;
                walls.push(([g, back.min(far)], [g + 1.0, back.max(far)]));
            }
        }
        walls
    }

    fn scene_of(walls: &[Rect]) -> Scene {
        Scene {
            boxes: walls
                .iter()
                .map(|(lo, hi)| SceneBox::solid([lo[0], lo[1], 0.0], [hi[0], hi[1], 2.5]))
                .collect(),
            // The LMS 200's range noise in its mm mode.
            noise: RangeNoise {
                bias_m: 0.0,
                sigma_m: 0.01,
            },
            seed: 7,
            ..Scene::default()
        }
    }

    /// A vehicle driving along y = 0 at `speed` m/s, and odometry that
    /// reads the same speed but turns `drift` rad/s to the left.
    struct Drift {
        speed: f64,
        drift: f64,
    }

    impl Drift {
        fn truth(&self, t: f64) -> Pose2 {
            Pose2::new(self.speed * t, 0.0, 0.0)
        }

        fn odometry(&self, t: f64) -> Pose2 {
            let (v, w) = (self.speed, self.drift);
            Pose2::new(v * (w * t).sin() / w, v * (1.0 - (w * t).cos()) / w, w * t)
        }

        fn motion(pose: impl Fn(f64) -> Pose2, t0: f64, t1: f64) -> Motion {
            Motion {
                start: StampedPose {
                    t_s: t0,
                    pose: pose(t0),
                },
                end: StampedPose {
                    t_s: t1,
                    pose: pose(t1),
                },
            }
        }

        /// Scan `i` as the scanner saw it, with the odometry's motion.
        fn scan(&self, scene: &Scene, i: u64) -> Scan {
            let dt = VARIANT.scan_duration_s();
            let (t0, t1) = (i as f64 * dt, (i + 1) as f64 * dt);
            let truth = Drift::motion(|t| self.truth(t), t0, t1);
            let mut scan = scene.scan(VARIANT, Units::Mm, &mount(), truth, i, t0);
            scan.motion = Drift::motion(|t| self.odometry(t), t0, t1);
            scan
        }
    }

    #[test]
    fn the_localiser_takes_a_heading_drift_out_of_odometry() {
        let walls = recessed_hallway();
        // A table and a cabinet the plan does not know of.
        let mut scene = scene_of(&walls);
        scene
            .boxes
            .extend(crate::synth::table(8.0, -1.2, 0.8, 1.0, 0.75));
        scene
            .boxes
            .push(SceneBox::solid([11.5, 0.8, 0.0], [12.3, 1.2, 1.9]));
        let prior = prior_of(&walls, (-3.0, -2.5), (31.0, 2.5), 0.05);
        let mut localiser = Localiser::new(&prior, mount(), LocaliserConfig::default());
        let mut mapper = crate::Mapper::new(crate::MapConfig::default(), mount()).unwrap();
        // 0.4°/s for 16 s along 16 m: 6.4° and 0.9 m off by the end.
        let drive = Drift {
            speed: 1.0,
            drift: 0.4f64.to_radians(),
        };
        let dt = VARIANT.scan_duration_s();
        let scans = (16.0 / dt).round() as u64;
        let (mut accepted, mut matches, mut worst, mut worst_yaw) = (0, 0, 0.0f64, 0.0f64);
        let (mut slowest, mut matching) = (std::time::Duration::ZERO, std::time::Duration::ZERO);
        for i in 0..scans {
            let mut scan = drive.scan(&scene, i);
            let started = std::time::Instant::now();
            let result = localiser.observe(&scan);
            slowest = slowest.max(started.elapsed());
            if let Some(r) = result {
                matching += started.elapsed();
                matches += 1;
                accepted += usize::from(r.outcome == Outcome::Accepted);
            }
            localiser.correct(&mut scan);
            mapper.integrate(&scan);
            let (t, pose) = (scan.motion.end.t_s, scan.motion.end.pose);
            if t > 1.0 {
                worst = worst.max(pose.distance_to(&drive.truth(t)));
                worst_yaw = worst_yaw.max(pose.yaw.abs());
            }
        }
        let t = scans as f64 * dt;
        let (truth, raw) = (drive.truth(t), drive.odometry(t));
        let corrected = localiser.correction().compose(&raw);
        eprintln!(
            "{accepted} of {matches} matches accepted, {:?} a match, slowest {slowest:?}; \
             worst error after 1 s {worst:.3} m, {:.3}°; at the end {corrected:?} against {truth:?}",
            matching / matches.max(1) as u32,
            worst_yaw.to_degrees()
        );
        assert!(raw.distance_to(&truth) > 0.8 && raw.yaw > 6f64.to_radians());
        assert!(corrected.distance_to(&truth) < 0.02, "{corrected:?}");
        assert!(corrected.yaw.abs() < 0.2f64.to_radians(), "{corrected:?}");
        // All along: the drift of a quarter second between matches (0.1°),
        // the points' gathering over it (half of that), the fine grid's
        // half step (0.05°), a rejected match now and then, and the pull
        // of the furniture's points near the walls.
        assert!(
            worst < 0.02 && worst_yaw < 0.3f64.to_radians(),
            "{worst} m, {worst_yaw} rad"
        );
        assert!(
            matches >= 60 && accepted >= matches / 4,
            "{accepted} of {matches}"
        );
        // The mapper fed the corrected scans mapped the walls where the
        // plan has them: at x = 15 m (1 m behind the end, seen from 4.4 m
        // back on, between recesses and furniture) the cells of both faces
        // are obstacles and the hallway between them floor (raw odometry
        // would have put them 0.8 m to the left).
        let grid = mapper.grid();
        let cell = |x: f64, y: f64| grid.get(grid.cell_of(x, y)).copied();
        for y in [1.225, -1.225] {
            assert!(cell(15.0, y).is_some_and(|c| c.is_lethal()), "y {y}");
        }
        for y in [-1.0, 0.0, 1.0] {
            let class = cell(15.0, y).map(|c| c.class);
            assert_eq!(class, Some(crate::Class::Floor), "y {y}");
        }
    }

    #[test]
    fn bad_scans_and_an_empty_prior_change_nothing() {
        let walls = recessed_hallway();
        let scene = scene_of(&walls);
        let prior = prior_of(&walls, (-3.0, -2.5), (31.0, 2.5), 0.05);
        let drive = Drift {
            speed: 1.0,
            drift: 0.4f64.to_radians(),
        };
        let mut localiser = Localiser::new(&prior, mount(), LocaliserConfig::default());
        let mut outcomes = Vec::new();
        for i in 0..40u64 {
            let mut scan = drive.scan(&scene, i);
            match i % 4 {
                0 => {
                    scan.motion.start.pose.x = f64::NAN;
                    scan.motion.end.pose.yaw = f64::NAN;
                }
                1 => {
                    for b in &mut scan.beams {
                        b.reading = match b.reading {
                            Reading::Range(_) => Reading::Range(f64::NAN),
                            other => other,
                        };
                    }
                }
                2 => {
                    for b in &mut scan.beams {
                        b.reading = Reading::NoEcho;
                    }
                    scan.attitude = Some(Attitude {
                        pitch_rad: f64::NAN,
                        roll_rad: 0.0,
                    });
                }
                _ => {
                    for b in &mut scan.beams {
                        b.t_s = f64::NAN;
                    }
                }
            }
            outcomes.extend(localiser.observe(&scan).map(|r| r.outcome));
            assert_eq!(localiser.correction(), Pose2::default());
        }
        // A scan without a time is ignored.
        let mut timeless = drive.scan(&scene, 40);
        timeless.t_s = f64::NAN;
        assert_eq!(localiser.observe(&timeless), None);
        assert!(!outcomes.is_empty());
        assert!(
            outcomes.iter().all(|o| *o == Outcome::TooFewPoints),
            "{outcomes:?}"
        );

        // A clock that stands still never matches, and gathers no more
        // than its cap (some 300 wall points a scan, 400 scans).
        let mut localiser = Localiser::new(&prior, mount(), LocaliserConfig::default());
        let mut stuck = drive.scan(&scene, 41);
        for b in &mut stuck.beams {
            b.t_s = stuck.t_s;
        }
        for _ in 0..400 {
            assert_eq!(localiser.observe(&stuck), None);
        }
        assert_eq!(localiser.points.len(), MAX_GATHERED);

        // Good scans against an empty prior: no match is good enough.
        let empty = PriorMap::from_image(&GridImage {
            width: 0,
            height: 0,
            pixels: vec![],
            resolution_m: 0.05,
            origin_m: [0.0, 0.0],
        });
        let mut localiser = Localiser::new(&empty, mount(), LocaliserConfig::default());
        let mut outcomes = Vec::new();
        for i in 0..20u64 {
            outcomes.extend(localiser.observe(&drive.scan(&scene, i)).map(|r| r.outcome));
        }
        assert_eq!(outcomes, vec![Outcome::Rejected, Outcome::Rejected]);
        assert_eq!(localiser.correction(), Pose2::default());
    }

    #[test]
    fn a_hallway_plan_of_480_000_pixels_scores_its_walls() {
        // 60 m × 20 m at 5 cm: a 2.4 m hallway along x at y = 10 m, in a
        // plan with the rest unknown.
        let walls = [([0.0, 8.6], [60.0, 8.8]), ([0.0, 11.2], [60.0, 11.4])];
        let prior = prior_of(&walls, (0.0, 0.0), (60.0, 20.0), 0.05);
        assert_eq!(prior.width * prior.height, 480_000);
        let started = std::time::Instant::now();
        let field = LikelihoodField::new(&prior, 0.05, 0.3);
        eprintln!("a field of 480 000 pixels: {:?}", started.elapsed());
        let close = |x: f64, y: f64, d: f64| {
            let (got, want) = (field.score_at(x, y), gaussian(d, 0.05));
            assert!(
                (got - want).abs() < 2e-3,
                "({x}, {y}): {got} against {want}"
            );
        };
        close(30.0, 8.8, 0.0);
        close(12.34, 11.2, 0.0);
        // 7 cm out into the hallway, 3 cm into a wall.
        close(30.0, 8.87, 0.07);
        close(30.0, 11.23, 0.03);
        assert_eq!(field.score_at(30.0, 10.0), 0.0);
    }

    #[test]
    fn a_corrected_scan_moves_by_the_correction() {
        use std::f64::consts::FRAC_PI_2;
        let mut localiser = Localiser::new(
            &prior_of(&recessed_hallway(), (-3.0, -2.5), (31.0, 2.5), 0.05),
            mount(),
            LocaliserConfig::default(),
        );
        // Odometry's frame 1 m along x and 2 m along y of the world's,
        // turned a quarter left: odometry's (1, 0) heading 0 is the world's
        // (1, 3) heading 90°.
        localiser.correction = Pose2::new(1.0, 2.0, FRAC_PI_2);
        let mut scan = Scan::with_variant(VARIANT, Units::Mm);
        scan.motion = Motion::stationary(Pose2::new(1.0, 0.0, 0.0), 0.0);
        scan.motion.end.pose = Pose2::new(0.0, -1.0, -0.5);
        localiser.correct(&mut scan);
        let (start, end) = (scan.motion.start.pose, scan.motion.end.pose);
        let eq = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(eq(start.x, 1.0) && eq(start.y, 3.0) && eq(start.yaw, FRAC_PI_2));
        assert!(eq(end.x, 2.0) && eq(end.y, 2.0) && eq(end.yaw, FRAC_PI_2 - 0.5));
    }
}
