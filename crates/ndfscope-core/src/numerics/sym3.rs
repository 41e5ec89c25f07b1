//! The eigen-system of a symmetric 3x3 matrix: the isolated eigenvalue by the
//! trigonometric closed form, its vector from the rows of A - lambda I, the other two by
//! one exact rotation of the 2x2 block left in the plane orthogonal to it (accurate for
//! close and zero eigenvalues there, where the closed form alone loses half the digits),
//! with cyclic Jacobi rotations where A is isotropic to 1e-9. Deterministic; one solver
//! for the whole project (the Gaussian method's covariance, the inspector's footprint
//! statistics).

/// A symmetric 3x3 matrix as its six distinct entries: xx, yy, zz, xy, xz, yz.
pub type Sym3 = [f64; 6];

/// Eigenvalues and the matching unit eigenvectors (`vectors[i]` belongs to `values[i]`):
/// the isolated eigenvalue first (the largest or the smallest, whichever lies at least
/// sqrt(3) p from the other two, p^2 = |A - tr(A)/3 I|^2 / 6), then the pair. A zero or
/// non-finite matrix gives zeros and the identity.
pub fn eigen(s: Sym3) -> ([f64; 3], [[f64; 3]; 3]) {
    let scale = s.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if !(scale.is_finite()) || scale == 0.0 {
        return (
            [0.0; 3],
            [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        );
    }
    let q = (s[0] + s[1] + s[2]) / 3.0;
    let (b0, b1, b2) = (s[0] - q, s[1] - q, s[2] - q);
    let off2 = s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
    let p = ((b0 * b0 + b1 * b1 + b2 * b2 + 2.0 * off2) / 6.0).sqrt();
    if p.is_nan() || p <= 1e-9 * scale {
        return eigen_jacobi(s);
    }
    // det((A - q I) / p) / 2 = cos(3 phi): the eigenvalues are q + 2 p cos(phi + 2 pi k/3).
    let det = b0 * (b1 * b2 - s[5] * s[5]) - s[3] * (s[3] * b2 - s[5] * s[4])
        + s[4] * (s[3] * s[5] - b1 * s[4]);
    let r = (det / (2.0 * p * p * p)).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    // r >= 0: phi <= pi/6 and the largest is isolated; else the smallest.
    let lambda = if r >= 0.0 {
        q + 2.0 * p * phi.cos()
    } else {
        q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos()
    };
    // Its vector: the longest cross product of two rows of A - lambda I (rank 2, its
    // other eigenvalues at least sqrt(3) p from 0).
    let rows = [
        [s[0] - lambda, s[3], s[4]],
        [s[3], s[1] - lambda, s[5]],
        [s[4], s[5], s[2] - lambda],
    ];
    let mut v0 = [0.0; 3];
    let mut best = -1.0;
    for (i, j) in [(0usize, 1usize), (0, 2), (1, 2)] {
        let c = cross(rows[i], rows[j]);
        let n = dot(c, c);
        if n > best {
            (best, v0) = (n, c);
        }
    }
    if !best.is_finite() || best <= 0.0 {
        return eigen_jacobi(s);
    }
    v0 = v0.map(|x| x / best.sqrt());
    // An orthonormal pair (u, w) orthogonal to v0, and A's 2x2 block on it.
    let u = if v0[0].abs() > v0[1].abs() {
        let l = (v0[0] * v0[0] + v0[2] * v0[2]).sqrt();
        [-v0[2] / l, 0.0, v0[0] / l]
    } else {
        let l = (v0[1] * v0[1] + v0[2] * v0[2]).sqrt();
        [0.0, v0[2] / l, -v0[1] / l]
    };
    let w = cross(v0, u);
    let (au, aw) = (apply(s, u), apply(s, w));
    let (m00, m01, m11) = (dot(u, au), dot(u, aw), dot(w, aw));
    // One Jacobi rotation zeroes m01 exactly.
    let (t, c, sn) = if m01.abs() <= 1e-300 {
        (0.0, 1.0, 0.0)
    } else {
        let theta = (m11 - m00) / (2.0 * m01);
        let t = if theta == 0.0 {
            1.0
        } else {
            theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
        };
        let c = 1.0 / (t * t + 1.0).sqrt();
        (t, c, t * c)
    };
    let v1 = [0, 1, 2].map(|k| c * u[k] - sn * w[k]);
    let v2 = [0, 1, 2].map(|k| sn * u[k] + c * w[k]);
    // The isolated value as v0's Rayleigh quotient (its error second order in v0's).
    let l0 = dot(v0, apply(s, v0));
    ([l0, m00 - t * m01, m11 + t * m01], [v0, v1, v2])
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// A x.
fn apply(s: Sym3, x: [f64; 3]) -> [f64; 3] {
    [
        s[0] * x[0] + s[3] * x[1] + s[4] * x[2],
        s[3] * x[0] + s[1] * x[1] + s[5] * x[2],
        s[4] * x[0] + s[5] * x[1] + s[2] * x[2],
    ]
}

/// [`eigen`] by cyclic Jacobi rotations, in the order the rotations leave them.
pub fn eigen_jacobi(s: Sym3) -> ([f64; 3], [[f64; 3]; 3]) {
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

    /// Covariances as the Gaussian method sees them: of sets of unit normals (rank 1
    /// to 3, values from 1e-8 to 1), rotated diagonals with a close or equal pair, and
    /// isotropic matrices perturbed by 1e-12 (the Jacobi fallback).
    fn cases() -> Vec<Sym3> {
        let mut out: Vec<Sym3> = vec![
            [0.3, 0.2, 0.5, 0.1, -0.05, 0.07],
            [1.0, 1.0 + 1e-9, 2.0, 1e-10, 0.0, 0.0],
            // u u^T + w w^T with u = (1, 1, 0)/sqrt 2, w = (0, 0, 1): eigenvalues 1, 1, 0.
            [0.5, 0.5, 1.0, 0.5, 0.0, 0.0],
            [2.0, 2.0, 2.0, 0.0, 0.0, 0.0],
            [1.0, 1.0 + 1e-12, 1.0, 1e-13, 0.0, -1e-13],
        ];
        let mut rng = super::super::rng::Rng::new(7);
        let mut unit = |spread: f64| {
            let (a, b) = (rng.next_f32() as f64, rng.next_f32() as f64);
            let t = spread * a;
            let p = std::f64::consts::TAU * b;
            [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
        };
        for i in 0..3000 {
            let spread = [1e-4, 1e-2, 0.3, 1.5][i % 4];
            let k = 1 + i % 5;
            let ns: Vec<[f64; 3]> = (0..k).map(|_| unit(spread)).collect();
            let m = [0, 1, 2].map(|a| ns.iter().map(|n| n[a]).sum::<f64>() / k as f64);
            let e = |a: usize, b: usize| {
                ns.iter().map(|n| n[a] * n[b]).sum::<f64>() / k as f64 - m[a] * m[b]
            };
            out.push([e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2)]);
        }
        for i in 0..300usize {
            // R diag(l, l (1 + d), m) R^T, R from two random unit vectors.
            let l = 10f64.powi(-((i % 7) as i32));
            let d = [0.0, 1e-14, 1e-9, 1e-4, 0.1][i % 5];
            let mm = [0.0, l, 3.0 * l, 1e-3 * l][i % 4];
            let a = unit(3.0);
            let h = unit(3.0);
            let b = cross(a, h);
            let nb = dot(b, b).sqrt();
            let b = b.map(|x| x / nb);
            let c = cross(a, b);
            let vals = [l, l * (1.0 + d), mm];
            let vs = [a, b, c];
            let e = |x: usize, y: usize| (0..3).map(|k| vals[k] * vs[k][x] * vs[k][y]).sum();
            out.push([e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(0, 2), e(1, 2)]);
        }
        out
    }

    #[test]
    fn vectors_are_orthonormal_eigenvectors() {
        // Residual |A v - lambda v| and orthonormality to 1e-13 (times the largest entry)
        // for the closed form and for Jacobi, and the same eigenvalues from both.
        let (mut worst_res, mut worst_orth, mut worst_diff) = (0.0f64, 0.0f64, 0.0f64);
        for s in cases() {
            let scale = s.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            if scale == 0.0 {
                // A single normal: zeros and the identity (known_eigenvalues).
                continue;
            }
            for solver in [eigen, eigen_jacobi] {
                let (vals, vecs) = solver(s);
                for i in 0..3 {
                    let av = apply(s, vecs[i]);
                    for k in 0..3 {
                        let res = (av[k] - vals[i] * vecs[i][k]).abs() / scale;
                        worst_res = worst_res.max(res);
                        assert!(res < 1e-13, "{s:?}: pair {i}: {res:e}");
                    }
                    for j in 0..3 {
                        let d = dot(vecs[i], vecs[j]);
                        let want = if i == j { 1.0 } else { 0.0 };
                        worst_orth = worst_orth.max((d - want).abs());
                        assert!((d - want).abs() < 1e-13, "{s:?}: {i}.{j} = {d}");
                    }
                }
            }
            let mut a = eigen(s).0;
            let mut b = eigen_jacobi(s).0;
            a.sort_by(f64::total_cmp);
            b.sort_by(f64::total_cmp);
            for (x, y) in a.iter().zip(&b) {
                let diff = (x - y).abs() / scale;
                worst_diff = worst_diff.max(diff);
                assert!(diff < 1e-13, "{s:?}: {a:?} vs {b:?}");
            }
        }
        println!(
            "worst residual {worst_res:.1e}, orthonormality {worst_orth:.1e}, \
             closed form vs Jacobi {worst_diff:.1e} (of the largest entry)"
        );
    }
}
