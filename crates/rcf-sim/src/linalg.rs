//! Sparse `LᵀDL` factorisation of a joint-space matrix with the sparsity of the kinematic tree
//! (Featherstone, RBDA §6.5, Tables 6.3 and 6.4): no fill-in, no allocation.
//!
//! A symmetric `n × n` matrix `H` whose only non-zero off-diagonal entries are `(k, i)` with `i`
//! an ancestor of `k` in a degree-of-freedom tree is stored compactly ([`TreeMatrix`]): its
//! diagonal, and for each row `k` the entries `H[k][i]` for the ancestors `i` of `k`, nearest
//! first, contiguously. The mass matrix has this pattern, and so does `M + dt Jᵀ B J` for a contact
//! whose Jacobian `J` is non-zero only on the degrees of freedom supporting its body. Since the
//! ancestors of an ancestor `i` of `k` are the tail of `k`'s chain after `i`, every inner loop
//! below runs over two contiguous slices.

/// No parent.
pub const NONE: usize = usize::MAX;

/// The degree-of-freedom tree: for each `k` its chain of ancestors, nearest first, stored
/// contiguously (the same offsets index the rows of a [`TreeMatrix`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TreeSparsity {
    n: usize,
    start: Vec<usize>,
    chain: Vec<usize>,
}

/// A symmetric matrix with the sparsity of a [`TreeSparsity`] (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct TreeMatrix {
    /// `H[k][k]`.
    pub diag: Vec<f64>,
    /// `H[k][ancestors(k)\[t\]]` at `offset(k) + t`.
    pub low: Vec<f64>,
}

impl TreeMatrix {
    /// Copies `o` (same sparsity) without allocating.
    pub fn copy_from(&mut self, o: &TreeMatrix) {
        self.diag.copy_from_slice(&o.diag);
        self.low.copy_from_slice(&o.low);
    }
}

impl TreeSparsity {
    /// From the parent array (`parent\[k\] < k`, or [`NONE`]).
    pub fn new(parent: &[usize]) -> Self {
        let n = parent.len();
        let mut start = Vec::with_capacity(n + 1);
        let mut chain = Vec::new();
        for k in 0..n {
            start.push(chain.len());
            let mut i = parent[k];
            while i != NONE {
                assert!(i < k, "parent {i} of {k} must precede it");
                chain.push(i);
                i = parent[i];
            }
        }
        start.push(chain.len());
        Self { n, start, chain }
    }

    /// Size of the matrix.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Ancestors of `k`, nearest first.
    #[inline]
    pub fn ancestors(&self, k: usize) -> &[usize] {
        &self.chain[self.start[k]..self.start[k + 1]]
    }

    /// Offset of row `k`'s ancestor entries in [`TreeMatrix::low`].
    #[inline]
    pub fn offset(&self, k: usize) -> usize {
        self.start[k]
    }

    /// A zero matrix of this sparsity.
    pub fn zeros(&self) -> TreeMatrix {
        TreeMatrix { diag: vec![0.0; self.n], low: vec![0.0; self.chain.len()] }
    }

    /// Factorises `h = Lᵀ D L` in place (`L` unit lower triangular in `low`, `D` in `diag`),
    /// RBDA Table 6.3. Returns `false` if a pivot is not positive (then `h` is garbage).
    pub fn ltdl_factor(&self, h: &mut TreeMatrix) -> bool {
        for k in (0..self.n).rev() {
            let hkk = h.diag[k];
            if hkk.is_nan() || hkk <= 0.0 {
                return false;
            }
            let (sk, d) = (self.start[k], self.start[k + 1] - self.start[k]);
            // Rows of the ancestors (offsets below sk) and row k, borrowed apart.
            let (above, rest) = h.low.split_at_mut(sk);
            let row_k = &mut rest[..d];
            let anc = &self.chain[sk..sk + d];
            for ii in 0..d {
                let i = anc[ii];
                let hki = row_k[ii];
                let a = hki / hkk;
                h.diag[i] -= a * hki;
                // Row i's ancestors are anc[ii + 1..]: its entries pair with row_k[ii + 1..].
                let si = self.start[i];
                let row_i = &mut above[si..si + (d - ii - 1)];
                for (hij, hkj) in row_i.iter_mut().zip(&row_k[ii + 1..]) {
                    *hij -= a * hkj;
                }
                row_k[ii] = a;
            }
        }
        true
    }

    /// Solves `h x = b` in place (`b` becomes `x`) with the factors of
    /// [`TreeSparsity::ltdl_factor`] (RBDA Table 6.4).
    pub fn ltdl_solve(&self, h: &TreeMatrix, b: &mut [f64]) {
        let n = self.n;
        // x = L⁻ᵀ b
        for i in (0..n).rev() {
            let bi = b[i];
            let (s, e) = (self.start[i], self.start[i + 1]);
            for (&j, l) in self.chain[s..e].iter().zip(&h.low[s..e]) {
                b[j] -= l * bi;
            }
        }
        // x = D⁻¹ x
        for i in 0..n {
            b[i] /= h.diag[i];
        }
        // x = L⁻¹ x
        for i in 0..n {
            let (s, e) = (self.start[i], self.start[i + 1]);
            let mut acc = b[i];
            for (&j, l) in self.chain[s..e].iter().zip(&h.low[s..e]) {
                acc -= l * b[j];
            }
            b[i] = acc;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// A random SPD matrix with the sparsity of a small branched tree: the compact LᵀDL solve
    /// equals nalgebra's dense LU solve.
    #[test]
    fn ltdl_matches_dense_solve() {
        // Tree: 0-1-2 (a chain like a free-flyer's first dofs), then two branches 3-4 and 5-6.
        let parent = [NONE, 0, 1, 2, 3, 2, 5];
        let n = parent.len();
        let ancestor = |mut k: usize, i: usize| {
            while k != NONE {
                if k == i {
                    return true;
                }
                k = parent[k];
            }
            false
        };
        // H = Σ over bodies of Jᵀ J with J supported on the chain: has the tree pattern and is SPD.
        let mut h = DMatrix::<f64>::identity(n, n) * 0.5;
        let mut seed = 1u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for leaf in 0..n {
            let mut j = DVector::zeros(n);
            for k in 0..n {
                if ancestor(leaf, k) {
                    j[k] = rnd();
                }
            }
            h += &j * j.transpose();
        }
        let b = DVector::from_fn(n, |i, _| (i as f64 + 1.0).sin());
        let x_ref = h.clone().lu().solve(&b).unwrap();
        let tree = TreeSparsity::new(&parent);
        let mut m = tree.zeros();
        for k in 0..n {
            m.diag[k] = h[(k, k)];
            for (t, &i) in tree.ancestors(k).iter().enumerate() {
                m.low[tree.offset(k) + t] = h[(k, i)];
            }
        }
        assert!(tree.ltdl_factor(&mut m));
        let mut x = b.as_slice().to_vec();
        tree.ltdl_solve(&m, &mut x);
        for i in 0..n {
            assert!((x[i] - x_ref[i]).abs() < 1e-12, "x[{i}] = {} vs {}", x[i], x_ref[i]);
        }
    }
}
