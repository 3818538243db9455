//! Recall at fixed addresses over the locations that matter: equations 2 and 5
//! (the bank estimates) computed only where the saliency is not cut to zero
//! ([`crate::kernels::saliency::CUT`]). At the recall temperature that is a few percent of
//! the locations, so the H banks are read for those rows only instead of all m.
//!
//! The result is the full pass's, bit for bit: the same squared distances, the
//! same smallest one, the same weights for the locations kept, and every sum in
//! the same order, chunk by chunk and lane by lane as the dense kernels add them;
//! the locations left out would only have added exact zeros (tested against the
//! dense pass). With an index ([`crate::kernels::index::KdTree`]) the distances are
//! computed only for the addresses within the cut, with the same result.

use crate::kernels::index::KdTree;
use crate::kernels::saliency::{CHUNK, squared_distances, weight};

/// The addresses a recall reads: m x n, row-major, with their index if one was built.
pub struct Addresses<'a> {
    pub w: &'a [f64],
    pub m: usize,
    pub n: usize,
    pub index: Option<&'a KdTree>,
}

/// The H x k bank estimates of perception `p` at temperature `lambda` into `est`
/// (banks H x m x k, row-major). With an index, only the addresses within the cut
/// are visited; without, every one.
pub fn bank_estimates(a: &Addresses, p: &[f64], lambda: f64, banks: &[f64], k: usize, est: &mut [f64]) {
    let (d2_min, near) = match a.index {
        Some(t) => t.within_cut(p, lambda),
        None => {
            let mut d2 = vec![0.0; a.m];
            squared_distances(a.w, a.n, p, &mut d2);
            let d2_min = d2.iter().copied().fold(f64::INFINITY, f64::min);
            (d2_min, d2.into_iter().enumerate().collect())
        }
    };
    estimates_from(&near, d2_min, lambda, banks, (a.m, k), est);
}

/// Equations 2 and 5 from the squared distances of the locations `near` (in index
/// order, every location with a weight above the cut among them).
fn estimates_from(
    near: &[(usize, f64)],
    d2_min: f64,
    lambda: f64,
    banks: &[f64],
    (m, k): (usize, usize),
    est: &mut [f64],
) {
    let h = banks.len() / (m * k);
    // The kept locations in order, with their weights; the normaliser as the dense
    // softmax adds it: per chunk, value j into lane j mod 8, the lanes pairwise,
    // the chunks in order.
    let mut kept: Vec<(usize, f64)> = Vec::with_capacity(near.len());
    let mut total = 0.0;
    let mut i0 = 0;
    while i0 < near.len() {
        let ci = near[i0].0 / CHUNK;
        let mut acc = [0.0f64; 8];
        let before = kept.len();
        let mut i = i0;
        while i < near.len() && near[i].0 / CHUNK == ci {
            let (j, d) = near[i];
            let v = weight(d, d2_min, lambda);
            if v != 0.0 {
                acc[j % 8] += v;
                kept.push((j, v));
            }
            i += 1;
        }
        if kept.len() > before {
            total += ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
        }
        i0 = i;
    }
    // Equation 5 per bank, as the dense bank sums add it: per chunk in order of the
    // locations, the chunks' partial sums added in chunk order.
    est.iter_mut().for_each(|e| *e = 0.0);
    let mut partial = vec![0.0; h * k];
    let mut i0 = 0;
    while i0 < kept.len() {
        let ci = kept[i0].0 / CHUNK;
        let i1 = i0 + kept[i0..].iter().take_while(|(j, _)| j / CHUNK == ci).count();
        partial.iter_mut().for_each(|a| *a = 0.0);
        for &(j, v) in &kept[i0..i1] {
            let sj = v / total;
            for i in 0..h {
                let row = &banks[(i * m + j) * k..][..k];
                for (a, b) in partial[i * k..(i + 1) * k].iter_mut().zip(row) {
                    *a += sj * b;
                }
            }
        }
        for (e, a) in est.iter_mut().zip(&partial) {
            *e += a;
        }
        i0 = i1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::simd::saliency_into;
    use crate::kernels::update::weighted_banks;
    use crate::rng::Rng;

    /// The same bits as the dense pass (the full saliency vector, then every bank
    /// row), with and without the index, from sharp to flat temperatures, for
    /// serial and parallel sizes, k = 2 and 3, and perceptions near and far from
    /// the addresses.
    #[test]
    fn sparse_recall_equals_the_dense_pass() {
        let mut rng = Rng::with_stream(9, 0);
        for (m, n, k, h) in [(37usize, 3usize, 2usize, 3usize), (3000, 16, 2, 9), (600, 5, 3, 4), (20000, 8, 2, 2)] {
            let w: Vec<f64> = (0..m * n).map(|_| rng.normal()).collect();
            let banks: Vec<f64> = (0..h * m * k).map(|_| rng.normal()).collect();
            let tree = KdTree::new(&w, n);
            for lambda in [1e-3, 0.05, 1.0, 100.0] {
                for scale in [0.0, 1.0, 10.0] {
                    let p: Vec<f64> = (0..n).map(|c| w[c] + scale * rng.normal()).collect();
                    let mut s = vec![0.0; m];
                    saliency_into(&w, n, &p, lambda, &mut s);
                    let mut want = vec![0.0; h * k];
                    weighted_banks(&banks, &s, m, k, &mut want);
                    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    for index in [None, Some(&tree)] {
                        let mut got = vec![0.0; h * k];
                        bank_estimates(&Addresses { w: &w, m, n, index }, &p, lambda, &banks, k, &mut got);
                        let with = index.is_some();
                        assert_eq!(bits(&got), bits(&want), "m {m} k {k} lambda {lambda} scale {scale} index {with}");
                    }
                }
            }
        }
    }

    /// The cut: a location whose weight is below e^-CUT of the winner's has
    /// saliency exactly 0, one just inside it does not.
    #[test]
    fn saliencies_beyond_the_cut_are_zero() {
        let lambda = 0.5;
        let w = [
            0.0,
            (crate::kernels::saliency::CUT * lambda * 0.999).sqrt(),
            (crate::kernels::saliency::CUT * lambda * 1.001).sqrt(),
        ];
        let mut s = [0.0; 3];
        saliency_into(&w, 1, &[0.0], lambda, &mut s);
        assert!(s[1] > 0.0 && s[1] < 1e-22, "{}", s[1]);
        assert_eq!(s[2], 0.0);
    }
}
