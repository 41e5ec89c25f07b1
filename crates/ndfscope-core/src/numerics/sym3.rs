//! The eigen-system of a symmetric 3x3 matrix, by cyclic Jacobi rotations: accurate for
//! close and zero eigenvalues (where the trigonometric closed form loses digits) and
//! deterministic. One solver for the whole project (the Gaussian method's covariance,
//! the inspector's footprint statistics).

/// A symmetric 3x3 matrix as its six distinct entries: xx, yy, zz, xy, xz, yz.
pub type Sym3 = [f64; 6];

/// Eigenvalues and the matching unit eigenvectors (`vectors[i]` belongs to `values[i]`),
/// in the order the rotations leave them. A zero or non-finite matrix gives zeros and
/// the identity.
pub fn eigen(s: Sym3) -> ([f64; 3], [[f64; 3]; 3]) {
    let mut a = [[s[0], s[3], s[4]], [s[3], s[1], s[5]], [s[4], s[5], s[2]]];
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    if !(scale.is_finite()) || scale == 0.0 {
        return ([0.0; 3], v);
    }
    for _sweep in 0..12 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        if off <= 1e-17 * scale {
            break;
        }
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            let apq = a[p][q];
            if apq.abs() <= 1e-300 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * apq);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let sn = t * c;
            // A <- J^T A J with the rotation in the (p, q) plane, which zeroes a_pq: the
            // diagonal moves by t a_pq, the third row r turns by the rotation.
            let r = 3 - p - q;
            a[p][p] -= t * apq;
            a[q][q] += t * apq;
            a[p][q] = 0.0;
            a[q][p] = 0.0;
            let (arp, arq) = (a[r][p], a[r][q]);
            a[r][p] = c * arp - sn * arq;
            a[r][q] = sn * arp + c * arq;
            a[p][r] = a[r][p];
            a[q][r] = a[r][q];
            for row in v.iter_mut() {
                let vp = row[p];
                let vq = row[q];
                row[p] = c * vp - sn * vq;
                row[q] = sn * vp + c * vq;
            }
        }
    }
    let vecs = [
        [v[0][0], v[1][0], v[2][0]],
        [v[0][1], v[1][1], v[2][1]],
        [v[0][2], v[1][2], v[2][2]],
    ];
    ([a[0][0], a[1][1], a[2][2]], vecs)
}

/// The eigenvalues alone, largest first.
pub fn eigenvalues_desc(s: Sym3) -> [f64; 3] {
    let mut e = eigen(s).0;
    e.sort_by(|a, b| b.total_cmp(a));
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(s: Sym3, x: [f64; 3]) -> [f64; 3] {
        [
            s[0] * x[0] + s[3] * x[1] + s[4] * x[2],
            s[3] * x[0] + s[1] * x[1] + s[5] * x[2],
            s[4] * x[0] + s[5] * x[1] + s[2] * x[2],
        ]
    }

    #[test]
    fn known_eigenvalues() {
        // [[2, 1, 0], [1, 2, 0], [0, 0, 5]]: 5, 3, 1.
        let e = eigenvalues_desc([2.0, 2.0, 5.0, 1.0, 0.0, 0.0]);
        for (x, y) in e.iter().zip([5.0, 3.0, 1.0]) {
            assert!((x - y).abs() < 1e-12, "{e:?}");
        }
        assert_eq!(eigenvalues_desc([0.0; 6]), [0.0; 3]);
        assert_eq!(
            eigenvalues_desc([f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0]),
            [0.0; 3]
        );
    }

    #[test]
    fn vectors_are_orthonormal_eigenvectors() {
        // A dense matrix with a close pair and a zero eigenvalue (a rank-2 covariance).
        let cases: [Sym3; 3] = [
            [0.3, 0.2, 0.5, 0.1, -0.05, 0.07],
            [1.0, 1.0 + 1e-9, 2.0, 1e-10, 0.0, 0.0],
            // u u^T + w w^T with u = (1, 1, 0)/sqrt 2, w = (0, 0, 1): eigenvalues 1, 1, 0.
            [0.5, 0.5, 1.0, 0.5, 0.0, 0.0],
        ];
        for s in cases {
            let (vals, vecs) = eigen(s);
            let scale = s.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for i in 0..3 {
                let av = apply(s, vecs[i]);
                for k in 0..3 {
                    assert!(
                        (av[k] - vals[i] * vecs[i][k]).abs() < 1e-13 * scale,
                        "{s:?}: pair {i}"
                    );
                }
                for j in 0..3 {
                    let d: f64 = (0..3).map(|k| vecs[i][k] * vecs[j][k]).sum();
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!((d - want).abs() < 1e-13, "{s:?}: {i}.{j} = {d}");
                }
            }
        }
    }
}
