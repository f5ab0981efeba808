//! Exact distances between a capsule's segment and triangles, and the bounds that let a BVH
//! skip whole boxes of triangles: what the clearance rule asks of a mesh, many times per track.

use nalgebra::{Point3, Vector3};

/// Closest point of triangle `abc` to `p` (Ericson, Real-Time Collision Detection, 5.1.5).
fn closest_on_triangle(
    p: &Point3<f64>,
    a: &Point3<f64>,
    b: &Point3<f64>,
    c: &Point3<f64>,
) -> Point3<f64> {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

/// Smallest distance between segments `p` and `q` (Ericson 5.1.9, clamped).
pub fn segment_segment(p: &[Point3<f64>; 2], q: &[Point3<f64>; 2]) -> f64 {
    let (d1, d2, r) = (p[1] - p[0], q[1] - q[0], p[0] - q[0]);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let eps = 1e-12;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p[0] + d1 * s) - (q[0] + d2 * t)).norm()
}

/// Smallest distance between segment `s` and triangle `t`: 0 when the segment pierces it,
/// otherwise the least of its ends to the triangle and of the segment to the three edges.
pub fn segment_triangle(s: &[Point3<f64>; 2], t: &[Point3<f64>; 3]) -> f64 {
    let [a, b, c] = t;
    let n = (b - a).cross(&(c - a));
    let (d0, d1) = (n.dot(&(s[0] - a)), n.dot(&(s[1] - a)));
    if (d0 <= 0.0 && d1 >= 0.0 || d0 >= 0.0 && d1 <= 0.0) && d0 != d1 {
        let x = s[0] + (s[1] - s[0]) * (d0 / (d0 - d1));
        // Inside when x is on the inner side of all three edges.
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|(u, v)| (*v - *u).cross(&(x - *u)).dot(&n) >= 0.0);
        if inside {
            return 0.0;
        }
    }
    let ends = s
        .iter()
        .map(|p| (closest_on_triangle(p, a, b, c) - p).norm())
        .fold(f64::INFINITY, f64::min);
    [(a, b), (b, c), (c, a)]
        .iter()
        .map(|(u, v)| segment_segment(s, &[**u, **v]))
        .fold(ends, f64::min)
}

/// Whether segment `s` comes within `r` of the box `[lo, hi]`, conservatively: it meets the box
/// grown by `r` on every side (a superset of the points within `r`). A slab test.
pub fn segment_near_box(
    s: &[Point3<f64>; 2],
    lo: &Vector3<f64>,
    hi: &Vector3<f64>,
    r: f64,
) -> bool {
    let d = s[1] - s[0];
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for k in 0..3 {
        let (a, b) = (lo[k] - r, hi[k] + r);
        if d[k].abs() < 1e-15 {
            if s[0][k] < a || s[0][k] > b {
                return false;
            }
            continue;
        }
        let inv = 1.0 / d[k];
        let (mut ta, mut tb) = ((a - s[0][k]) * inv, (b - s[0][k]) * inv);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        t0 = t0.max(ta);
        t1 = t1.min(tb);
        if t0 > t1 {
            return false;
        }
    }
    true
}

/// Distance from point `p` to segment `s`.
pub fn point_segment(p: &Point3<f64>, s: &[Point3<f64>; 2]) -> f64 {
    let d = s[1] - s[0];
    let len2 = d.norm_squared();
    let t = if len2 > 0.0 {
        ((p - s[0]).dot(&d) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (s[0] + d * t - p).norm()
}

/// A lower bound of the distance from segment `s` to the box `[lo, hi]`: the larger of the gap
/// between the segment's own bounding box and the box, and the distance from the box's centre
/// less its half diagonal.
pub fn segment_box_gap(s: &[Point3<f64>; 2], lo: &Vector3<f64>, hi: &Vector3<f64>) -> f64 {
    let (slo, shi) = (s[0].coords.inf(&s[1].coords), s[0].coords.sup(&s[1].coords));
    let gap = Vector3::from_fn(|k, _| (lo[k] - shi[k]).max(slo[k] - hi[k]).max(0.0));
    let centre = Point3::from((lo + hi) * 0.5);
    gap.norm()
        .max(point_segment(&centre, s) - 0.5 * (hi - lo).norm())
}

/// The distance from segment `s` to the box `[lo, hi]` (0 when they meet). The squared
/// distance along the segment is a convex piecewise quadratic in its parameter, with pieces
/// where a coordinate crosses a face's plane: each piece's minimum is found exactly.
pub fn segment_box_distance(s: &[Point3<f64>; 2], lo: &Vector3<f64>, hi: &Vector3<f64>) -> f64 {
    let d = s[1] - s[0];
    let mut cuts = [0.0; 8];
    let mut n = 2;
    cuts[1] = 1.0;
    for k in 0..3 {
        for plane in [lo[k], hi[k]] {
            let t = (plane - s[0][k]) / d[k];
            if t.is_finite() && t > 0.0 && t < 1.0 {
                cuts[n] = t;
                n += 1;
            }
        }
    }
    let cuts = &mut cuts[..n];
    cuts.sort_unstable_by(f64::total_cmp);
    let outside = |t: f64| {
        let x = s[0] + d * t;
        Vector3::from_fn(|k, _| (lo[k] - x[k]).max(x[k] - hi[k]).max(0.0))
    };
    let mut best = outside(0.0).norm().min(outside(1.0).norm());
    for w in cuts.windows(2) {
        // On this piece each coordinate is below, inside or above the box throughout: the
        // squared distance is sum_k (x_k(t) - face_k)^2 over the outside coordinates.
        let mid = outside(0.5 * (w[0] + w[1]));
        let (mut a, mut b) = (0.0, 0.0);
        for k in (0..3).filter(|&k| mid[k] > 0.0) {
            let face = if s[0][k] + d[k] * 0.5 * (w[0] + w[1]) < lo[k] {
                lo[k]
            } else {
                hi[k]
            };
            a += d[k] * d[k];
            b += d[k] * (s[0][k] - face);
        }
        let t = if a > 0.0 {
            (-b / a).clamp(w[0], w[1])
        } else {
            w[0]
        };
        best = best.min(outside(t).norm());
    }
    best
}

/// A lower bound of the distance from segment `s` to triangle `t`: from its centroid, less the
/// centroid's largest distance to a vertex. Cheaper than [`segment_triangle`].
pub fn segment_triangle_bound(s: &[Point3<f64>; 2], t: &[Point3<f64>; 3]) -> f64 {
    let c = Point3::from((t[0].coords + t[1].coords + t[2].coords) / 3.0);
    let r = t.iter().map(|v| (v - c).norm_squared()).fold(0.0, f64::max);
    point_segment(&c, s) - r.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn p(x: f64, y: f64, z: f64) -> Point3<f64> {
        Point3::new(x, y, z)
    }

    /// Brute force: the least distance over a fine sampling of the segment to the triangle.
    fn sampled(s: &[Point3<f64>; 2], t: &[Point3<f64>; 3]) -> f64 {
        (0..=2000)
            .map(|i| {
                let x = s[0] + (s[1] - s[0]) * (i as f64 / 2000.0);
                (closest_on_triangle(&x, &t[0], &t[1], &t[2]) - x).norm()
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn segment_triangle_cases() {
        let t = [p(0.0, 0.0, 0.0), p(10.0, 0.0, 0.0), p(0.0, 10.0, 0.0)];
        assert_eq!(
            segment_triangle(&[p(1.0, 1.0, -1.0), p(1.0, 1.0, 1.0)], &t),
            0.0
        );
        assert!((segment_triangle(&[p(1.0, 1.0, 2.0), p(1.0, 1.0, 5.0)], &t) - 2.0).abs() < 1e-12);
        let beside = segment_triangle(&[p(-3.0, -1.0, 4.0), p(-3.0, 20.0, 4.0)], &t);
        assert!((beside - 5.0).abs() < 1e-12, "{beside}");
    }

    proptest! {
        #[test]
        fn segment_triangle_matches_sampling(c in proptest::collection::vec(-100.0f64..100.0, 15)) {
            let s = [p(c[0], c[1], c[2]), p(c[3], c[4], c[5])];
            let t = [p(c[6], c[7], c[8]), p(c[9], c[10], c[11]), p(c[12], c[13], c[14])];
            let exact = segment_triangle(&s, &t);
            let brute = sampled(&s, &t);
            // Sampling overestimates by at most half a sample's spacing.
            let spacing = (s[1] - s[0]).norm() / 2000.0;
            prop_assert!(exact <= brute + 1e-9, "{} > {}", exact, brute);
            prop_assert!(exact >= brute - spacing - 1e-9, "{} < {}", exact, brute);
        }

        #[test]
        fn box_tests_never_miss(c in proptest::collection::vec(-100.0f64..100.0, 6), r in 0.0f64..30.0) {
            let s = [p(c[0], c[1], c[2]), p(c[3], c[4], c[5])];
            let (lo, hi) = (Vector3::new(-10.0, -20.0, -5.0), Vector3::new(15.0, 5.0, 25.0));
            // The exact distance to the box, sampled finely along the segment.
            let d = (0..=1000).map(|i| {
                let x = s[0] + (s[1] - s[0]) * (i as f64 / 1000.0);
                Vector3::from_fn(|k, _| (lo[k] - x[k]).max(x[k] - hi[k]).max(0.0)).norm()
            }).fold(f64::INFINITY, f64::min);
            prop_assert!(segment_box_gap(&s, &lo, &hi) <= d + 1e-9);
            // The exact distance: never above the sampled one, below it by at most a sample's
            // spacing times the slope.
            let exact = segment_box_distance(&s, &lo, &hi);
            prop_assert!(exact <= d + 1e-9 && exact >= d - (s[1] - s[0]).norm() / 1000.0 - 1e-9);
            let t = [p(c[0], c[2], c[4]), p(c[1], c[3], c[5]), p(r, -r, 2.0 * r)];
            prop_assert!(segment_triangle_bound(&s, &t) <= segment_triangle(&s, &t) + 1e-9);
            if d <= r {
                prop_assert!(segment_near_box(&s, &lo, &hi, r));
            }
        }
    }
}
