//! Non-negative least squares (Lawson & Hanson's active-set method) on the normal
//! equations, for the few weights gamma of equation 6.

/// Solves min ||A x - b||^2 subject to x >= 0, given the Gram matrix G = A^T A
/// (h x h, row-major) and c = A^T b. h is small (the number of motor banks), so the
/// normal equations are solved directly; a ridge of 1e-12 * trace(G) keeps the
/// inner systems solvable when two columns of A coincide.
pub fn nnls_gram(g: &[f64], c: &[f64], h: usize) -> Vec<f64> {
    let trace: f64 = (0..h).map(|i| g[i * h + i]).sum();
    let ridge = 1e-12 * trace.max(f64::MIN_POSITIVE);
    let scale = c.iter().fold(0.0f64, |a, v| a.max(v.abs())).max(trace);
    let tol = 1e-12 * scale.max(f64::MIN_POSITIVE);
    let mut x = vec![0.0; h];
    let mut passive = vec![false; h];
    for _outer in 0..(3 * h + 3) {
        // Gradient of -0.5||Ax-b||^2: w = c - G x.
        let w: Vec<f64> = (0..h).map(|i| c[i] - (0..h).map(|j| g[i * h + j] * x[j]).sum::<f64>()).collect();
        let candidate = (0..h).filter(|&i| !passive[i] && w[i] > tol).max_by(|&a, &b| w[a].total_cmp(&w[b]));
        let Some(j) = candidate else { break };
        passive[j] = true;
        for _inner in 0..(3 * h + 3) {
            let z = solve_passive(g, c, h, &passive, ridge);
            if (0..h).all(|i| !passive[i] || z[i] > 0.0) {
                x = z;
                break;
            }
            let mut alpha = f64::INFINITY;
            for i in 0..h {
                if passive[i] && z[i] <= 0.0 {
                    alpha = alpha.min(x[i] / (x[i] - z[i]));
                }
            }
            for i in 0..h {
                x[i] += alpha * (z[i] - x[i]);
                if passive[i] && x[i] <= tol {
                    passive[i] = false;
                    x[i] = 0.0;
                }
            }
        }
    }
    x
}

/// Solves G_PP z_P = c_P by Gaussian elimination with partial pivoting; z is 0 off P.
fn solve_passive(g: &[f64], c: &[f64], h: usize, passive: &[bool], ridge: f64) -> Vec<f64> {
    let idx: Vec<usize> = (0..h).filter(|&i| passive[i]).collect();
    let p = idx.len();
    let mut a = vec![0.0; p * (p + 1)];
    for (r, &i) in idx.iter().enumerate() {
        for (s, &j) in idx.iter().enumerate() {
            a[r * (p + 1) + s] = g[i * h + j] + if r == s { ridge } else { 0.0 };
        }
        a[r * (p + 1) + p] = c[i];
    }
    for col in 0..p {
        let piv = (col..p)
            .max_by(|&r1, &r2| a[r1 * (p + 1) + col].abs().total_cmp(&a[r2 * (p + 1) + col].abs()))
            .unwrap_or(col);
        if piv != col {
            for s in 0..=p {
                a.swap(col * (p + 1) + s, piv * (p + 1) + s);
            }
        }
        let d = a[col * (p + 1) + col];
        if d == 0.0 {
            continue;
        }
        for r in (col + 1)..p {
            let f = a[r * (p + 1) + col] / d;
            for s in col..=p {
                a[r * (p + 1) + s] -= f * a[col * (p + 1) + s];
            }
        }
    }
    let mut zp = vec![0.0; p];
    for r in (0..p).rev() {
        let mut v = a[r * (p + 1) + p];
        for s in (r + 1)..p {
            v -= a[r * (p + 1) + s] * zp[s];
        }
        let d = a[r * (p + 1) + r];
        zp[r] = if d == 0.0 { 0.0 } else { v / d };
    }
    let mut z = vec![0.0; h];
    for (r, &i) in idx.iter().enumerate() {
        z[i] = zp[r];
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gram(a: &[f64], b: &[f64], rows: usize, h: usize) -> (Vec<f64>, Vec<f64>) {
        let mut g = vec![0.0; h * h];
        let mut c = vec![0.0; h];
        for r in 0..rows {
            for i in 0..h {
                c[i] += a[r * h + i] * b[r];
                for j in 0..h {
                    g[i * h + j] += a[r * h + i] * a[r * h + j];
                }
            }
        }
        (g, c)
    }

    #[test]
    fn recovers_nonnegative_solution() {
        // b = 0.3 a0 + 0.7 a2 exactly.
        let a = [1.0, 0.0, 2.0, 0.5, 1.0, 1.0, 2.0, 3.0, 0.0, 1.0, 1.0, 4.0];
        let rows = 4;
        let b: Vec<f64> = (0..rows).map(|r| 0.3 * a[r * 3] + 0.7 * a[r * 3 + 2]).collect();
        let (g, c) = gram(&a, &b, rows, 3);
        let x = nnls_gram(&g, &c, 3);
        assert!((x[0] - 0.3).abs() < 1e-8 && x[1].abs() < 1e-8 && (x[2] - 0.7).abs() < 1e-8, "{x:?}");
    }

    #[test]
    fn clamps_negative_coefficient() {
        // Unconstrained solution has a negative weight on column 1.
        let a = [1.0, 1.0, 2.0, 1.0, 3.0, 1.0];
        let b = [1.0, 2.5, 4.0];
        let (g, c) = gram(&a, &b, 3, 2);
        let x = nnls_gram(&g, &c, 2);
        assert!(x.iter().all(|v| *v >= 0.0));
        // With x1 = 0 the best x0 is (a0.b)/(a0.a0) = 18/14.
        assert!((x[0] - 18.0 / 14.0).abs() < 1e-9 && x[1] == 0.0, "{x:?}");
    }
}
