//! Normalisation, CRITIC weights and the weighted criterion xi* (paper eq. 10-13, method
//! section 7).

use crate::criteria::Xi;

/// Largest value of each criterion over the feasible set (0 for an empty set).
pub fn maxima(xis: &[&Xi]) -> Vec<f64> {
    let n = xis
        .first()
        .map_or(crate::criteria::CRITERIA.len(), |x| x.values().len());
    let mut m = vec![0.0f64; n];
    for x in xis {
        for (t, m) in m.iter_mut().enumerate() {
            *m = m.max(x[t]);
        }
    }
    m
}

/// `xi_t / max_t`, 0 where the maximum is 0.
pub fn normalise(xi: &Xi, max: &[f64]) -> Vec<f64> {
    max.iter()
        .enumerate()
        .map(|(t, &m)| if m > 0.0 { xi[t] / m } else { 0.0 })
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

fn population_std(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len() as f64).sqrt()
}

fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let (sa, sb) = (population_std(a), population_std(b));
    if sa == 0.0 || sb == 0.0 {
        return 0.0;
    }
    let (ma, mb) = (mean(a), mean(b));
    let cov = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - ma) * (y - mb))
        .sum::<f64>()
        / a.len() as f64;
    (cov / (sa * sb)).clamp(-1.0, 1.0)
}

/// CRITIC weights of the normalised criteria (rows: candidates, columns: criteria) over the
/// criteria marked `used`: `C_t = sigma_t sum_s (1 - r_st)` with sums over the used criteria,
/// `w = C / sum C`, weight 0 for the others, and equal weights among the used ones when
/// `sum C = 0` (for example a single feasible candidate).
pub fn critic_weights(normalised: &[Vec<f64>], used: &[bool]) -> Vec<f64> {
    let k = used.iter().filter(|u| **u).count().max(1) as f64;
    let equal: Vec<f64> = used
        .iter()
        .map(|&u| if u { 1.0 / k } else { 0.0 })
        .collect();
    if normalised.is_empty() {
        return equal;
    }
    let criteria = used.len();
    let cols: Vec<Vec<f64>> = (0..criteria)
        .map(|t| normalised.iter().map(|x| x[t]).collect())
        .collect();
    let c: Vec<f64> = (0..criteria)
        .map(|t| {
            if !used[t] {
                return 0.0;
            }
            population_std(&cols[t])
                * (0..criteria)
                    .filter(|&s| used[s])
                    .map(|s| {
                        1.0 - if s == t {
                            1.0
                        } else {
                            pearson(&cols[s], &cols[t])
                        }
                    })
                    .sum::<f64>()
        })
        .collect();
    let total: f64 = c.iter().sum();
    if total <= 0.0 || !total.is_finite() {
        return equal;
    }
    c.iter().map(|c| c / total).collect()
}

/// `sum_t w_t xi*_t`.
pub fn weighted(normalised: &[f64], w: &[f64]) -> f64 {
    normalised.iter().zip(w).map(|(x, w)| x * w).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_table() {
        // Normalised table (columns already divided by their maxima):
        //   t1: 1.0, 0.5, 0.0   t2: 0.0, 0.5, 1.0   t3: 1.0, 1.0, 1.0
        // sigma1 = sigma2 = sqrt(1/6); sigma3 = 0; r12 = -1; r13 = r23 = 0 (t3 constant).
        // C1 = sigma1 ((1 - r12) + (1 - r13)) = sqrt(1/6) * 3, C2 the same, C3 = 0.
        let all = [true; 3];
        let table = [[1.0, 0.0, 1.0], [0.5, 0.5, 1.0], [0.0, 1.0, 1.0]].map(Vec::from);
        let w = critic_weights(&table, &all);
        assert!(
            (w[0] - 0.5).abs() < 1e-12 && (w[1] - 0.5).abs() < 1e-12 && w[2].abs() < 1e-12,
            "{w:?}"
        );
        // A less symmetric table, worked by hand:
        //   t1: 1, 0.5  t2: 0.25, 1  t3: 1, 1  -> sigma1 = 0.25, sigma2 = 0.375, sigma3 = 0,
        //   r12 = -1, r13 = r23 = 0: C1 = 0.25 * 3 = 0.75, C2 = 0.375 * 3 = 1.125, sum 1.875.
        let w = critic_weights(&[vec![1.0, 0.25, 1.0], vec![0.5, 1.0, 1.0]], &all);
        assert!(
            (w[0] - 0.4).abs() < 1e-12 && (w[1] - 0.6).abs() < 1e-12 && w[2].abs() < 1e-12,
            "{w:?}"
        );
        assert_eq!(critic_weights(&[vec![0.3, 0.2, 0.1]], &all), [1.0 / 3.0; 3]);
        // Any number of criteria; an unused one gets no weight.
        let w = critic_weights(
            &[vec![1.0, 0.0, 7.0, 1.0], vec![0.0, 1.0, 3.0, 1.0]],
            &[true, true, false, true],
        );
        assert!(
            (w[0] - 0.5).abs() < 1e-12 && (w[1] - 0.5).abs() < 1e-12 && w[2] == 0.0,
            "{w:?}"
        );
    }

    #[test]
    fn normalise_divides_by_the_maximum() {
        let xis = [vec![2.0, 0.0, 1.0], vec![4.0, 0.0, 0.5]].map(Xi::from_values);
        let m = maxima(&[&xis[0], &xis[1]]);
        assert_eq!(normalise(&xis[0], &m), [0.5, 0.0, 1.0]);
    }
}
