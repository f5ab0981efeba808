//! Exact set cover by branch and bound, for small target sets (docs/method.md section 11).

/// Exact set cover by branch and bound: the fewest of `sets` whose union is `target`, better
/// than `best`; branches on the uncovered element with the fewest covering sets. Stops after
/// 200,000 nodes (then `best` is the best found).
pub(super) fn branch(
    sets: &[(usize, Vec<u64>)],
    target: &[u64],
    covered: &[u64],
    taken: &mut Vec<usize>,
    best: &mut Vec<usize>,
    nodes: &mut usize,
) {
    *nodes += 1;
    if *nodes > 200_000 || taken.len() + 1 >= best.len() && !is_covered(covered, target) {
        return;
    }
    if is_covered(covered, target) {
        if taken.len() < best.len() {
            *best = taken.clone();
        }
        return;
    }
    // The uncovered element with the fewest sets.
    let mut pick: Option<(usize, usize)> = None;
    for (w, (t, c)) in target.iter().zip(covered).enumerate() {
        let mut free = t & !c;
        while free != 0 {
            let b = free.trailing_zeros() as usize;
            free &= free - 1;
            let e = w * 64 + b;
            let k = sets.iter().filter(|(_, s)| s[w] >> b & 1 == 1).count();
            if pick.is_none_or(|(_, best_k)| k < best_k) {
                pick = Some((e, k));
            }
        }
    }
    let Some((e, _)) = pick else {
        return;
    };
    let (w, b) = (e / 64, e % 64);
    let mut options: Vec<&(usize, Vec<u64>)> =
        sets.iter().filter(|(_, s)| s[w] >> b & 1 == 1).collect();
    options.sort_by_key(|(_, s)| {
        std::cmp::Reverse(
            s.iter()
                .zip(covered)
                .map(|(x, c)| (x & !c).count_ones())
                .sum::<u32>(),
        )
    });
    for (k, s) in options {
        let next: Vec<u64> = covered.iter().zip(s).map(|(a, b)| a | b).collect();
        taken.push(*k);
        branch(sets, target, &next, taken, best, nodes);
        taken.pop();
    }
}

fn is_covered(covered: &[u64], target: &[u64]) -> bool {
    covered.iter().zip(target).all(|(c, t)| t & !c == 0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_cover_beats_greedy() {
        // Greedy takes the big middle set first and needs three; two suffice.
        let mk = |e: &[usize]| {
            let mut b = vec![0u64; 1];
            for &i in e {
                b[0] |= 1 << i;
            }
            b
        };
        let sets = vec![
            (0, mk(&[0, 1, 2, 3])),
            (1, mk(&[2, 3, 4, 5, 6])),
            (2, mk(&[4, 5, 6, 7])),
            (3, mk(&[0, 1, 7])),
        ];
        let target = mk(&[0, 1, 2, 3, 4, 5, 6, 7]);
        let mut best = vec![1, 0, 2];
        let mut nodes = 0;
        branch(&sets, &target, &[0], &mut Vec::new(), &mut best, &mut nodes);
        assert_eq!(best.len(), 2);
    }
}
