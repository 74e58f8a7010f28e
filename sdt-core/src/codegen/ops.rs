//! What both back ends print: the evaluation lowered once into typed
//! operations with their constant tables. A back end formats these (Rust
//! `const` arrays of tuples, C `static const` arrays of structs, and the
//! short loops that walk them); it decides nothing about the model.

use nalgebra::DMatrix;

/// A size of the model, printed as a name (`NX`) or a number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Dim {
    /// States, `NX`.
    X,
    /// Inputs, `NU`.
    U,
    /// Outputs, `NY`.
    Y,
}

/// One block of the constant part `[A0 B0; C0 D0]` of `M`: the start of
/// every evaluation.
#[derive(Debug, Clone)]
pub(crate) struct Constant {
    /// `A0`, `B0`, `C0` or `D0`.
    pub name: &'static str,
    /// Its number of rows and of columns.
    pub dims: (Dim, Dim),
    pub values: DMatrix<f64>,
}

/// A constant table walked by a short loop: entries of a few index fields
/// and at most one real field. The nonzero entries of the LFT data are
/// emitted as such tables, not as one statement per entry, so that the
/// code grows with the number of nonzeros and compiles in seconds however
/// large the loop.
#[derive(Debug, Clone)]
pub(crate) struct Table {
    /// Name in lower case (the Rust back end writes it in upper case).
    pub name: &'static str,
    /// Names of the index fields.
    pub indices: &'static [&'static str],
    /// Name of the real field, if the entries have one.
    pub real: Option<&'static str>,
    /// The index fields, entry after entry.
    index_data: Vec<usize>,
    /// The real fields, entry after entry.
    real_data: Vec<f64>,
    len: usize,
}

impl Table {
    pub(crate) fn new(
        name: &'static str,
        indices: &'static [&'static str],
        real: Option<&'static str>,
    ) -> Table {
        Table {
            name,
            indices,
            real,
            index_data: Vec::new(),
            real_data: Vec::new(),
            len: 0,
        }
    }

    /// Appends an entry of index fields only.
    pub(crate) fn push(&mut self, indices: &[usize]) {
        debug_assert!(self.real.is_none() && indices.len() == self.indices.len());
        self.index_data.extend_from_slice(indices);
        self.len += 1;
    }

    /// Appends an entry: its index fields and its real field.
    pub(crate) fn push_real(&mut self, indices: &[usize], real: f64) {
        debug_assert!(self.real.is_some() && indices.len() == self.indices.len());
        self.index_data.extend_from_slice(indices);
        self.real_data.push(real);
        self.len += 1;
    }

    /// Number of entries.
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    pub(crate) fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The entries: their index fields, and their real field if the table
    /// has one.
    pub(crate) fn entries(&self) -> impl Iterator<Item = (&[usize], Option<f64>)> + '_ {
        let n = self.indices.len();
        (0..self.len()).map(move |e| {
            (
                &self.index_data[e * n..(e + 1) * n],
                self.real.map(|_| self.real_data[e]),
            )
        })
    }
}

/// One step of the loop solve `w = Delta (I - D22 Delta)^-1 [C2 D21]`,
/// one row of `w` per occurrence, on the columns `cols` of `[x; u]` (the
/// others are zero); the steps run in the order of
/// [`super::ordering::components`].
#[derive(Debug, Clone)]
pub(crate) enum Step {
    /// Occurrence `occurrence`, which depends on no unsolved one:
    /// `t = r + sum_j D22[i][j] w[j]`, then `w[i] = g t` with
    /// `g = d / (1 - self_coef d)`, `d` the value of block `block`
    /// (`g = d` without a self-loop).
    Row {
        occurrence: usize,
        block: usize,
        /// `D22[i][i]` when it is not zero.
        self_coef: Option<f64>,
        /// `init (k; v)`: the nonzero entries of `r`, row `i` of
        /// `[C2 D21]`, `k` indexing `cols`.
        init: Table,
        /// `deps (j; v)`: the nonzero `D22[i][j]`, `j != i`.
        deps: Table,
    },
    /// Occurrences that depend on one another (a strongly connected
    /// component): `L t = r + sum D22[.][j] w[j]` over them, by a
    /// partially pivoted LU of size `occurrences.len()`, then `w = Delta t`.
    Loop {
        occurrences: Vec<usize>,
        /// `loop (a, b, k; v)`: `L[a][b] -= v d[k]` from `L = I`, for the
        /// nonzero `v = D22[occurrences[a]][occurrences[b]]`, `k` the
        /// block of occurrence `b`.
        lu: Table,
        /// `init (a, k; v)`: `t[a][k] = v`, the nonzero entries of the rows
        /// of `[C2 D21]`.
        init: Table,
        /// `deps (a, j; v)`: `t[a] += v w[j]`, `j` outside the component.
        deps: Table,
        /// `solved (i, k)`, entry `a`: `w[i] = d[k] t[a]`.
        solved: Table,
    },
}

/// `[A B; C D] += [B2; D12] w` over the nonzero terms, after the copy of
/// the constant part: only the entries written here can be non-finite.
#[derive(Debug, Clone)]
pub(crate) struct OutputProduct {
    /// `cols (c)`: the columns of `[x; u]` on which `w` lives, sorted.
    pub cols: Table,
    /// How many of `cols` are state columns (they come first).
    pub nk_x: usize,
    /// `out_terms (j; v)`: the nonzero `[B2; D12][row][j]`, row after row.
    pub terms: Table,
    /// `out_rows (row, first, end)`: the rows of `[xd; y]` that `w`
    /// changes, their terms `out_terms[first..end]` (one loop branching on
    /// the row, the Rust form).
    pub rows: Table,
    /// `state_rows`, `output_rows (row, first, end)`: the same rows split
    /// by the matrix they write, numbered as rows of `[A B]` and of
    /// `[C D]` (a loop per matrix, the C form).
    pub state_rows: Table,
    pub output_rows: Table,
}

/// The loop and the output product of a model whose loop is one large
/// group of coupled occurrences, through low-rank factors and a Schur basis
/// worked out at generation time (chosen by [`super::plan`] for a group of
/// at least 16 occurrences whose loop is well conditioned over the range,
/// when it costs fewer flops than the [`Step`]s and the [`OutputProduct`]):
///
/// * `[C2 D21] = U V^T` and `[B2; D12] = P Q^T` (rank `r2`, `r1`, from the
///   SVD, on the nonzero columns and rows only): the loop solves `r2`
///   right-hand sides instead of one per column of `[x; u]`, and
///   `[A B; C D] = M11 + P K V^T` with the `r1 x r2` matrix
///   `K = Q^T Delta (I - D22 Delta)^-1 U`;
/// * the occurrences of the block with the most of them (`n`, value `d_t`)
///   come last, the `s` others first; the dominant diagonal block of
///   `D22` in real Schur form `N = Z T Z^T` (`T` quasi upper triangular,
///   exact zeros below its 1x1 and 2x2 diagonal blocks, orthogonal `Z`),
///   so that `I - d_t N` is `Z (I - d_t T) Z^T`: a back substitution over
///   the diagonal blocks, `O(n^2)` per right-hand side, no factorisation
///   per call;
/// * `T` split further into diagonal groups by a well-conditioned
///   similarity `X` where its eigenvalues are apart (the frequency
///   response's Bavely-Stewart splitting): `T` then stands for
///   `X^-1 T X`, zero between the groups, `Z` for `Z X` (in `G0`, `F`,
///   `L`), and the back substitution runs within each group;
/// * the other occurrences by their Schur complement, an `s x s` LU with
///   the runtime's condition estimate.
///
/// Per call, with `y` the dominant occurrences in the Schur basis and `e`
/// `Delta` times the other ones:
/// `(I - d_t T) [Yu Yn E] = G0`; `(I - (Noo + d_t F Yn) Delta_o) x = Uo + d_t F Yu`,
/// `e = Delta_o x`; `y = Yu + Yn e`; `z = [e; d_t y]`; `K = L z`
/// (or `P K` directly, `H = L z`, when `P` is folded into `L`);
/// `[A B; C D] += P K V^T` on `rows` x `cols`. The columns `E` of `G0` are
/// fixed probing vectors of unit 1-norm: `max |(I - d_t T)^-1 e|_1` over
/// them (times `x_cond` when `T` is split), times
/// `1 + |d_t| |T|_1 >= |I - d_t T|_1` (`T` the Schur form), is the
/// condition estimate of the back substitution.
///
/// Rows of the per-call arrays are padded to multiples of 4 entries
/// (constant trip counts that compilers vectorise without a remainder):
/// `G0` has `k1` columns (`Yu`, `Yn`, then `E` filling the padding),
/// `y`, `z`, `K` have `r2p` (the entries past `r2` are never read into
/// the result), `V^T` has `ncols_p` (zero past `cols`).
#[derive(Debug, Clone)]
pub(crate) struct LowRank {
    /// Size of the dominant block, its index among the LFT blocks.
    pub n: usize,
    pub block_t: usize,
    /// The block of each of the `s` other occurrences.
    pub other_blocks: Vec<usize>,
    /// Ranks of `[C2 D21]` and of `[B2; D12]`.
    pub r2: usize,
    pub r1: usize,
    /// `r2` rounded up to a multiple of 4.
    pub r2p: usize,
    /// Columns of `G0`: `r2 + s + 1` rounded up to a multiple of 4.
    pub k1: usize,
    /// `T`, `n x n`.
    pub t: DMatrix<f64>,
    /// `|T|_1` of the Schur form (before any splitting).
    pub t_norm1: f64,
    /// `|X|_1 |X^-1|_1` of the splitting similarity (1 when `T` is not
    /// split): `|(I - d_t T)^-1|_1 <= x_cond |(I - d_t X^-1 T X)^-1|_1`.
    pub x_cond: f64,
    /// The diagonal blocks of `T` (first row, 1 or 2 rows, end of the
    /// diagonal group that holds it), last first: the order of the back
    /// substitution, which runs within each group.
    pub diagonal: Vec<(usize, usize, usize)>,
    /// `G0 = [Z^T U_t, Z^T D22[t][o], E]`, `n x k1`.
    pub g0: DMatrix<f64>,
    /// `F = D22[o][t] Z`, `s x n`.
    pub f: DMatrix<f64>,
    /// `Noo = D22[o][o]`, `s x s`.
    pub n_oo: DMatrix<f64>,
    /// `Uo`, `s x r2`.
    pub u_o: DMatrix<f64>,
    /// `L = [Qo^T, Qt^T Z]` (`r1 x (s + n)`), or `P L` when `p` is `None`.
    pub l: DMatrix<f64>,
    /// `P` on `rows` (`rows x r1`), or `None` when folded into `l`.
    pub p: Option<DMatrix<f64>>,
    /// `V^T` on `cols` (`r2 x ncols_p`, zero past `cols`).
    pub vt: DMatrix<f64>,
    /// The rows of `[xd; y]` that change, sorted.
    pub rows: Vec<usize>,
    /// How many of `rows` are state rows (they come first).
    pub nrows_x: usize,
    /// The columns of `[x; u]` that change, sorted.
    pub cols: Vec<usize>,
    /// How many of `cols` are state columns (they come first).
    pub ncols_x: usize,
}

impl LowRank {
    /// Number of other occurrences.
    pub(crate) fn s(&self) -> usize {
        self.other_blocks.len()
    }

    /// Rows of `K` (or of `H`): `r1`, or the number of rows when `P` is
    /// folded into `L`.
    pub(crate) fn nl(&self) -> usize {
        self.l.nrows()
    }

    /// The first estimator column of `G0`.
    pub(crate) fn est(&self) -> usize {
        self.r2 + self.s()
    }
}

/// The name of table `name` of step `n` of the loop solve at module (file)
/// scope, read by `eval` and by the sensitivities: `s{n}_{name}` (the Rust
/// back end writes it in upper case, the C one prefixes the model's name).
pub(crate) fn step_table(n: usize, name: &str) -> String {
    format!("s{n}_{name}")
}
