//! Plane polygons (floor patches, holes): containment, overlap, and their
//! cutting into trapezoids between vertical lines, which is how the floor
//! is built from patches laid over each other and holes cut through them.

/// A point in plan, metres.
pub(crate) type Point = [f64; 2];

/// Lengths below this are nil, metres.
const EPS: f64 = 1e-9;

/// Twice the signed area: positive when the corners run counter-clockwise.
pub(crate) fn twice_signed_area(polygon: &[Point]) -> f64 {
    edges(polygon).map(|(a, b)| a[0] * b[1] - b[0] * a[1]).sum()
}

/// The polygon's closed ring of edges.
pub(crate) fn edges(polygon: &[Point]) -> impl Iterator<Item = (Point, Point)> + '_ {
    let n = polygon.len();
    (0..n).map(move |i| (polygon[i], polygon[(i + 1) % n]))
}

/// Whether `p` lies inside (even-odd rule; on an edge counts as either).
pub(crate) fn contains(polygon: &[Point], p: Point) -> bool {
    let mut inside = false;
    for (a, b) in edges(polygon) {
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Whether the outline is an axis-aligned rectangle (its bounding box).
pub(crate) fn is_axis_rectangle(polygon: &[Point]) -> bool {
    polygon.len() == 4 && edges(polygon).all(|(a, b)| a[0] == b[0] || a[1] == b[1])
}

/// The bounding box: (min, max).
pub(crate) fn bounds(polygon: &[Point]) -> (Point, Point) {
    polygon.iter().fold(
        ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
        |(lo, hi), p| {
            (
                [lo[0].min(p[0]), lo[1].min(p[1])],
                [hi[0].max(p[0]), hi[1].max(p[1])],
            )
        },
    )
}

/// The narrowest the polygon is across, measured square to each of its
/// edges (exact for a convex polygon; for a concave one, its hull's).
pub(crate) fn narrowest_width(polygon: &[Point]) -> f64 {
    edges(polygon)
        .filter_map(|(a, b)| {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = dx.hypot(dy);
            (len > EPS).then(|| {
                let across = |p: &Point| ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx) / len;
                let (lo, hi) = polygon
                    .iter()
                    .map(across)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    });
                hi - lo
            })
        })
        .fold(f64::INFINITY, f64::min)
}

/// Whether the two polygons share more than edges or corners: some of
/// the plane, however little, lies inside both.
pub(crate) fn overlap(a: &[Point], b: &[Point]) -> bool {
    trapezoids(&[a, b], |p| {
        (contains(a, p) && contains(b, p)).then_some(())
    })
    .iter()
    .any(|t| t.area() > 1e-12)
}

/// Whether the polygon and the rectangle `min`–`max` share some area.
pub(crate) fn overlaps_rect(polygon: &[Point], min: Point, max: Point) -> bool {
    let rect = [min, [max[0], min[1]], max, [min[0], max[1]]];
    overlap(polygon, &rect)
}

/// A piece of the plane between the vertical lines `x[0]` and `x[1]`,
/// bounded below and above by straight lines (their heights `lo` and `hi`
/// at the two x), and what covers it.
#[derive(Copy, Clone, Debug, PartialEq)]
pub(crate) struct Trapezoid<O> {
    pub(crate) x: [f64; 2],
    pub(crate) lo: [f64; 2],
    pub(crate) hi: [f64; 2],
    pub(crate) owner: O,
}

impl<O> Trapezoid<O> {
    /// Its corners, counter-clockwise from the lower left.
    pub(crate) fn corners(&self) -> [Point; 4] {
        [
            [self.x[0], self.lo[0]],
            [self.x[1], self.lo[1]],
            [self.x[1], self.hi[1]],
            [self.x[0], self.hi[0]],
        ]
    }

    pub(crate) fn area(&self) -> f64 {
        0.5 * (self.x[1] - self.x[0]) * ((self.hi[0] - self.lo[0]) + (self.hi[1] - self.lo[1]))
    }

    /// Whether it is an axis-aligned rectangle.
    pub(crate) fn is_rectangle(&self) -> bool {
        (self.lo[0] - self.lo[1]).abs() < EPS && (self.hi[0] - self.hi[1]).abs() < EPS
    }
}

/// Cuts the plane along every vertical line through a corner of the
/// polygons or a crossing of their edges, and each strip between two such
/// lines along the edges that cross it, into trapezoids; keeps those
/// `owner_at` (asked at a point inside each) gives an owner, joining a
/// trapezoid to its neighbour in the strip before when both lie between
/// the same two edges and have the same owner.
pub(crate) fn trapezoids<O: Copy + PartialEq>(
    polygons: &[&[Point]],
    owner_at: impl Fn(Point) -> Option<O>,
) -> Vec<Trapezoid<O>> {
    let lines: Vec<(Point, Point)> = polygons
        .iter()
        .flat_map(|p| edges(p))
        .filter(|(a, b)| (a[0] - b[0]).abs() > EPS)
        .map(|(a, b)| if a[0] <= b[0] { (a, b) } else { (b, a) })
        .collect();
    let y_at = |i: usize, x: f64| {
        let (a, b) = lines[i];
        a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0])
    };
    let cuts = cut_lines(polygons, &lines);
    let mut out = Vec::new();
    // Trapezoids reaching the strip before, with the edges below and above.
    let mut open: Vec<(usize, usize, Trapezoid<O>)> = Vec::new();
    for strip in cuts.windows(2) {
        let (xa, xb) = (strip[0], strip[1]);
        let xm = 0.5 * (xa + xb);
        let mut crossing: Vec<(usize, f64)> = (0..lines.len())
            .filter(|&i| lines[i].0[0] <= xa + EPS && lines[i].1[0] >= xb - EPS)
            .map(|i| (i, y_at(i, xm)))
            .collect();
        crossing.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut next = Vec::new();
        for pair in crossing.windows(2) {
            let ((i, yi), (j, yj)) = (pair[0], pair[1]);
            if yj - yi < EPS {
                continue;
            }
            let Some(owner) = owner_at([xm, 0.5 * (yi + yj)]) else {
                continue;
            };
            let (lo, hi) = ([y_at(i, xa), y_at(i, xb)], [y_at(j, xa), y_at(j, xb)]);
            let continues = open.iter().position(|(oi, oj, t)| {
                *oi == i && *oj == j && t.owner == owner && (t.x[1] - xa).abs() < EPS
            });
            let piece = match continues {
                Some(k) => {
                    let (_, _, mut t) = open.swap_remove(k);
                    (t.x[1], t.lo[1], t.hi[1]) = (xb, lo[1], hi[1]);
                    t
                }
                None => Trapezoid {
                    x: [xa, xb],
                    lo,
                    hi,
                    owner,
                },
            };
            next.push((i, j, piece));
        }
        out.extend(open.drain(..).map(|(_, _, t)| t));
        open = next;
    }
    out.extend(open.into_iter().map(|(_, _, t)| t));
    out
}

/// The x of every corner and of every crossing of two edges, sorted, each
/// once.
fn cut_lines(polygons: &[&[Point]], lines: &[(Point, Point)]) -> Vec<f64> {
    let mut xs: Vec<f64> = polygons
        .iter()
        .flat_map(|p| p.iter().map(|q| q[0]))
        .collect();
    for (i, a) in lines.iter().enumerate() {
        for b in &lines[i + 1..] {
            if let Some(x) = crossing_x(*a, *b) {
                xs.push(x);
            }
        }
    }
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < EPS);
    xs
}

/// The first two edges (by index, edge i running from corner i) that are
/// not neighbours and yet meet: an outline that crosses itself.
pub(crate) fn first_crossing(polygon: &[Point]) -> Option<(usize, usize)> {
    let n = polygon.len();
    let edge = |i: usize| (polygon[i], polygon[(i + 1) % n]);
    (0..n)
        .flat_map(|i| (i + 2..n).map(move |j| (i, j)))
        .filter(|&(i, j)| !(i == 0 && j == n - 1))
        .find(|&(i, j)| crossing_x(edge(i), edge(j)).is_some())
}

/// Where two segments cross inside both, its x.
fn crossing_x((p, p2): (Point, Point), (q, q2): (Point, Point)) -> Option<f64> {
    let r = [p2[0] - p[0], p2[1] - p[1]];
    let s = [q2[0] - q[0], q2[1] - q[1]];
    let denom = r[0] * s[1] - r[1] * s[0];
    if denom.abs() < EPS * EPS {
        return None;
    }
    let d = [q[0] - p[0], q[1] - p[1]];
    let t = (d[0] * s[1] - d[1] * s[0]) / denom;
    let u = (d[0] * r[1] - d[1] * r[0]) / denom;
    ((0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u)).then(|| p[0] + t * r[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: [Point; 4] = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];

    fn total_area<O>(ts: &[Trapezoid<O>]) -> f64 {
        ts.iter().map(Trapezoid::area).sum()
    }

    #[test]
    fn a_square_less_a_diamond_is_cut_into_pieces_of_the_right_area() {
        // The diamond's corners touch the square's edge midpoints: it
        // covers half the square.
        let diamond = [[1.0, 0.0], [2.0, 1.0], [1.0, 2.0], [0.0, 1.0]];
        let pieces = trapezoids(&[&SQUARE, &diamond], |p| {
            (contains(&SQUARE, p) && !contains(&diamond, p)).then_some(())
        });
        assert!((total_area(&pieces) - 2.0).abs() < 1e-12);
        let inside = trapezoids(&[&diamond], |p| contains(&diamond, p).then_some(()));
        assert!((total_area(&inside) - 2.0).abs() < 1e-12);
        // The diamond's two halves (left and right of x = 1).
        assert_eq!(inside.len(), 2);
    }

    #[test]
    fn a_rectangle_is_one_piece_and_pieces_join_across_strips() {
        let pieces = trapezoids(&[&SQUARE], |_| Some(()));
        assert_eq!(pieces.len(), 1);
        assert!(pieces[0].is_rectangle());
        // A hole cuts the square into the strips left and right of it and
        // the pieces below and above it.
        let hole = [[1.0, 1.0], [1.5, 1.0], [1.5, 1.5], [1.0, 1.5]];
        let around = trapezoids(&[&SQUARE, &hole], |p| (!contains(&hole, p)).then_some(()));
        assert!((total_area(&around) - 3.75).abs() < 1e-12);
        assert_eq!(around.len(), 4);
        // A rectangle beside the square cuts the plane at its corners'
        // x, but the square's pieces run on between the same two edges
        // and join again: two pieces in all.
        let beside = [[0.5, 3.0], [0.8, 3.0], [0.8, 4.0], [0.5, 4.0]];
        let both = trapezoids(&[&SQUARE, &beside], |p| {
            (contains(&SQUARE, p) || contains(&beside, p)).then_some(())
        });
        assert_eq!(both.len(), 2);
        assert!((total_area(&both) - 4.3).abs() < 1e-12);
    }

    #[test]
    fn overlap_needs_shared_area_not_a_shared_edge() {
        let right = SQUARE.map(|p| [p[0] + 2.0, p[1]]);
        assert!(!overlap(&SQUARE, &right));
        let shifted = SQUARE.map(|p| [p[0] + 1.9, p[1] + 1.9]);
        assert!(overlap(&SQUARE, &shifted));
        // Turned 45° about its centre: the corners reach out of the square.
        let c = 1.0;
        let turned: Vec<Point> = (0..4)
            .map(|k| {
                let a = std::f64::consts::FRAC_PI_2 * f64::from(k);
                [c + a.cos(), c + a.sin()]
            })
            .collect();
        assert!(overlap(&SQUARE, &turned));
        assert!(overlaps_rect(&turned, [1.9, 0.9], [2.5, 1.1]));
        assert!(!overlaps_rect(&turned, [1.9, 1.9], [2.5, 2.5]));
    }

    #[test]
    fn widths_and_orientation() {
        assert!((narrowest_width(&SQUARE) - 2.0).abs() < 1e-12);
        let strip = [[0.0, 0.0], [3.0, 3.0], [3.0, 3.1], [0.0, 0.1]];
        // A strip 0.1 m high in y, leaning at 45°: 0.1 · cos 45° across.
        assert!((narrowest_width(&strip) - 0.1 / 2f64.sqrt()).abs() < 1e-9);
        assert!(twice_signed_area(&SQUARE) > 0.0);
        let clockwise: Vec<Point> = SQUARE.iter().rev().copied().collect();
        assert!((twice_signed_area(&clockwise) + 8.0).abs() < 1e-12);
        assert!(contains(&SQUARE, [1.0, 1.0]) && !contains(&SQUARE, [2.5, 1.0]));
        assert_eq!(first_crossing(&SQUARE), None);
        let bow_tie = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]];
        assert_eq!(first_crossing(&bow_tie), Some((0, 2)));
    }
}
