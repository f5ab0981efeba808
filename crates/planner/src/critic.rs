//! Normalisation, CRITIC weights and the weighted criterion xi* (paper eq. 10-13, method
//! section 7).

/// Largest value of each criterion over the feasible set.
pub fn maxima(xis: &[[f64; 3]]) -> [f64; 3] {
    let mut m = [0.0f64; 3];
    for x in xis {
        for t in 0..3 {
            m[t] = m[t].max(x[t]);
        }
    }
    m
}

/// `xi_t / max_t`, 0 where the maximum is 0.
pub fn normalise(xi: &[f64; 3], max: &[f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|t| if max[t] > 0.0 { xi[t] / max[t] } else { 0.0 })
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

/// CRITIC weights of the normalised criteria: `C_t = sigma_t sum_s (1 - r_st)`, `w = C / sum C`,
/// equal weights when `sum C = 0` (for example a single feasible candidate).
pub fn critic_weights(normalised: &[[f64; 3]]) -> [f64; 3] {
    critic_weights_of(normalised, [true; 3])
}

/// CRITIC weights over the criteria marked `used` only (sums over used criteria; weight 0 for
/// the others; equal weights among the used ones when `sum C = 0`).
pub fn critic_weights_of(normalised: &[[f64; 3]], used: [bool; 3]) -> [f64; 3] {
    let k = used.iter().filter(|u| **u).count().max(1) as f64;
    let equal = used.map(|u| if u { 1.0 / k } else { 0.0 });
    if normalised.is_empty() {
        return equal;
    }
    let cols: Vec<Vec<f64>> = (0..3)
        .map(|t| normalised.iter().map(|x| x[t]).collect())
        .collect();
    let c: Vec<f64> = (0..3)
        .map(|t| {
            if !used[t] {
                return 0.0;
            }
            population_std(&cols[t])
                * (0..3)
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
    [c[0] / total, c[1] / total, c[2] / total]
}

/// `w1 xi*_1 + w2 xi*_2 + w3 xi*_3`.
pub fn weighted(normalised: &[f64; 3], w: &[f64; 3]) -> f64 {
    (0..3).map(|t| normalised[t] * w[t]).sum()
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
        let table = [[1.0, 0.0, 1.0], [0.5, 0.5, 1.0], [0.0, 1.0, 1.0]];
        let w = critic_weights(&table);
        assert!(
            (w[0] - 0.5).abs() < 1e-12 && (w[1] - 0.5).abs() < 1e-12 && w[2].abs() < 1e-12,
            "{w:?}"
        );
        // A less symmetric table, worked by hand:
        //   t1: 1, 0.5  t2: 0.25, 1  t3: 1, 1  -> sigma1 = 0.25, sigma2 = 0.375, sigma3 = 0,
        //   r12 = -1, r13 = r23 = 0: C1 = 0.25 * 3 = 0.75, C2 = 0.375 * 3 = 1.125, sum 1.875.
        let w = critic_weights(&[[1.0, 0.25, 1.0], [0.5, 1.0, 1.0]]);
        assert!(
            (w[0] - 0.4).abs() < 1e-12 && (w[1] - 0.6).abs() < 1e-12 && w[2].abs() < 1e-12,
            "{w:?}"
        );
        assert_eq!(critic_weights(&[[0.3, 0.2, 0.1]]), [1.0 / 3.0; 3]);
    }

    #[test]
    fn normalise_divides_by_the_maximum() {
        let xis = [[2.0, 0.0, 1.0], [4.0, 0.0, 0.5]];
        let m = maxima(&xis);
        assert_eq!(normalise(&xis[0], &m), [0.5, 0.0, 1.0]);
    }
}
