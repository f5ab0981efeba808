//! The stations' visiting order with the least platform travel: exact (Held-Karp) for up to 12
//! stations, nearest neighbour and 2-opt beyond.

use nalgebra::Vector3;

/// The shortest open route through `points` (any start): its order and length.
pub fn route(points: &[Vector3<f64>]) -> (Vec<usize>, f64) {
    let n = points.len();
    if n <= 1 {
        return ((0..n).collect(), 0.0);
    }
    let d = |a: usize, b: usize| (points[a] - points[b]).norm();
    let order = if n <= 12 {
        held_karp(n, &d)
    } else {
        // Nearest neighbour from every start, then 2-opt; the shortest.
        (0..n)
            .map(|start| two_opt(nearest_neighbour(n, start, &d), &d))
            .min_by(|a, b| length(a, &d).total_cmp(&length(b, &d)))
            .expect("a route")
    };
    let l = length(&order, &d);
    (order, l)
}

fn length(order: &[usize], d: &impl Fn(usize, usize) -> f64) -> f64 {
    // A fold from +0: an empty `sum` of floats is -0.0, printed "-0".
    order
        .windows(2)
        .map(|w| d(w[0], w[1]))
        .fold(0.0, |a, b| a + b)
}

/// The exact shortest open route of `n` points by Held-Karp over subsets: cost[set][last] of
/// the shortest path visiting `set` and ending at `last`.
fn held_karp(n: usize, d: &impl Fn(usize, usize) -> f64) -> Vec<usize> {
    let full = 1usize << n;
    let mut cost = vec![f64::INFINITY; full * n];
    let mut from = vec![usize::MAX; full * n];
    for s in 0..n {
        cost[(1 << s) * n + s] = 0.0;
    }
    for set in 1..full {
        for last in 0..n {
            let c = cost[set * n + last];
            if set & (1 << last) == 0 || !c.is_finite() {
                continue;
            }
            for next in 0..n {
                if set & (1 << next) != 0 {
                    continue;
                }
                let (ns, nc) = (set | (1 << next), c + d(last, next));
                if nc < cost[ns * n + next] {
                    cost[ns * n + next] = nc;
                    from[ns * n + next] = last;
                }
            }
        }
    }
    let all = full - 1;
    let mut last = (0..n)
        .min_by(|&a, &b| cost[all * n + a].total_cmp(&cost[all * n + b]))
        .expect("stations");
    let mut order = vec![last];
    let mut set = all;
    while from[set * n + last] != usize::MAX {
        let prev = from[set * n + last];
        set &= !(1 << last);
        last = prev;
        order.push(last);
    }
    order.reverse();
    order
}

/// The route that always goes to the nearest point left, from `start`.
fn nearest_neighbour(n: usize, start: usize, d: &impl Fn(usize, usize) -> f64) -> Vec<usize> {
    let mut order = vec![start];
    let mut left: Vec<usize> = (0..n).filter(|&i| i != start).collect();
    while !left.is_empty() {
        let last = *order.last().expect("non-empty");
        let (k, _) = left
            .iter()
            .enumerate()
            .min_by(|a, b| d(last, *a.1).total_cmp(&d(last, *b.1)))
            .expect("left");
        order.push(left.swap_remove(k));
    }
    order
}

/// `order` improved by reversing pieces while that shortens the open route.
fn two_opt(mut order: Vec<usize>, d: &impl Fn(usize, usize) -> f64) -> Vec<usize> {
    let n = order.len();
    let mut improved = true;
    while improved {
        improved = false;
        for i in 0..n - 1 {
            for j in i + 2..n {
                let tail = |a: usize| if j + 1 < n { d(a, order[j + 1]) } else { 0.0 };
                let before = d(order[i], order[i + 1]) + tail(order[j]);
                let after = d(order[i], order[j]) + tail(order[i + 1]);
                if after < before - 1e-9 {
                    order[i + 1..=j].reverse();
                    improved = true;
                }
            }
        }
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn route_is_exact_for_few_stations_and_good_beyond() {
        let pts: Vec<Vector3<f64>> = [0.0, 3.0, 1.0, 2.0]
            .iter()
            .map(|&x| Vector3::new(x * 1000.0, 0.0, 0.0))
            .collect();
        let (order, len) = route(&pts);
        assert!((len - 3000.0).abs() < 1e-9);
        assert!(order == [0, 2, 3, 1] || order == [1, 3, 2, 0]);
        let line: Vec<Vector3<f64>> = (0..20)
            .map(|i| Vector3::new(((i * 7) % 20) as f64 * 100.0, 0.0, 0.0))
            .collect();
        let (_, len) = route(&line);
        assert!((len - 1900.0).abs() < 1e-6, "{len}");
    }
}
