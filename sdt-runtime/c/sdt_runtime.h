/* The numerical kernels of the sdt runtime in C99 (CODEGEN.md): one file
   per module of the Rust runtime crate `sdt-runtime` (lib.c, status.c,
   lu.c, balance.c, hessenberg.c, schur.c, block_diagonal.c,
   closed_form.c, freq_response.c, expm.c), the same functions under the
   same names (`sdt_<module>_<function>`, or `sdt_<function>` when the
   Rust name already says the module), the same algorithms in the same
   order of operations, with the same constants.

   Sizes are arguments: matrices are row-major arrays of doubles (`a[i * n
   + j]` is row i, column j), and every array a kernel needs besides its
   operands is passed in as work space of the size given by the macros
   below, so that nothing allocates and the stack use is the caller's.
   Statuses are the bit flags of CODEGEN.md, combined by OR. */
#ifndef SDT_RUNTIME_H
#define SDT_RUNTIME_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

/* Storage class of the kernel functions: external in the shared runtime
   (sdt_runtime.c), `static` when the kernels are emitted into a model's
   own .c file. */
#ifndef SDT_KERNEL
#define SDT_KERNEL
#endif

/* Status bits (CODEGEN.md; the Rust runtime's `Status`). */
#define SDT_OK 0
/* A parameter lies outside its declared range (the model is still evaluated). */
#define SDT_OUT_OF_RANGE 1
/* Singular or ill-conditioned: a loop solve whose condition estimate
   exceeds SDT_CONDITION_LIMIT, or j w at a pole. */
#define SDT_SINGULAR 2
/* A result is not finite. */
#define SDT_NOT_FINITE 4
/* A bad argument: nothing is computed. */
#define SDT_BAD_ARGUMENT 8

/* Machine epsilon and smallest normal number of the precision (DBL_EPSILON,
   DBL_MIN; FLT_ in the single-precision runtime): the Schur deflation, the
   block-diagonal pivot and the pole tests. */
#include <float.h>

/* Condition number above which a loop solve is reported SDT_SINGULAR
   (about 1 / (1e4 eps): at least four significant digits survive). In
   single precision (sdt_f32_runtime.h) the limit is restated (the Rust
   runtime's instantiate::CONDITION_LIMIT_F32), where cond eps is 1.2e-3. */
#define SDT_CONDITION_LIMIT 1e12
/* From this many frequencies on, a model's freqresp_many prepares the
   block-diagonal form (sdt_freq_response_new); below, the Hessenberg form. */
#define SDT_BLOCK_DIAGONAL_FROM 16

/* Work space (doubles) of sdt_lu_solve and sdt_lu_solve_cond for order n;
   they also take n ints of pivots. */
#define SDT_LU_WORK(n) (3 * (n))
/* Work space (doubles) of sdt_hessenberg_reduce. */
#define SDT_HESSENBERG_WORK(nx, nu) (2 * (nx) + (nu))
/* Work space (doubles) of sdt_expm for order n; it also takes n ints. */
#define SDT_EXPM_WORK(n) (8 * (n) * (n) + SDT_LU_WORK(n))
/* Work space (doubles) of sdt_zero_order_hold; it also takes nx + nu ints. */
#define SDT_ZERO_ORDER_HOLD_WORK(nx, nu) \
    (((nx) + (nu)) * ((nx) + (nu)) + SDT_EXPM_WORK((nx) + (nu)))
/* Boundary (bytes) on which sdt_freq_response_bind starts the terms. */
#define SDT_FREQ_RESPONSE_ALIGN 64
/* Storage (doubles) of sdt_freq_response_bind; it also takes 2 nx ints.
   The last 16 are slack, so that the terms can start on a boundary of
   SDT_FREQ_RESPONSE_ALIGN bytes (an integer constant, so that the
   generator can evaluate the size). */
#define SDT_FREQ_RESPONSE_DOUBLES(nx, nu, ny) \
    (4 * (nx) * (nx) + (nx) * (nu) + (ny) * (nx) + (ny) * (nu) + 4 * (nx) \
     + (nx) * (ny) * (nu) + 2 * (nx) * (nu) + 8 * (nx) + 4 * (nu) + 16)
/* Copies of each coefficient in the table of sdt_closed_form_sum (at
   most 2): without AVX two, so that a 128-bit vector of two entries
   multiplies one load of two copies (SSE2 has no broadcast load: one
   copy costs a load and a shuffle per coefficient); with AVX one, which
   the fused multiply-add broadcasts as it loads it. */
#if defined(__AVX__)
#define SDT_CLOSED_FORM_LANES 1
/* Index in that table (nx terms) of copy 0 of the coefficient of term s
   at frequency slot f (0 or 1), part 0 (real) or 1 (imaginary): with one
   copy, an array of nx per slot and part (with the four of a term
   adjacent, GCC loads them as one vector and permutes it). */
#define SDT_CLOSED_FORM_COEF(nx, s, f, part) ((2 * (f) + (part)) * (nx) + (s))
#else
#define SDT_CLOSED_FORM_LANES 2
/* With two copies, the eight of a term adjacent. */
#define SDT_CLOSED_FORM_COEF(nx, s, f, part) ((4 * (s) + 2 * (f) + (part)) * SDT_CLOSED_FORM_LANES)
#endif

/* A model prepared for repeated frequency evaluation (the Rust runtime's
   `FreqResponse`): the arrays point into the storage given to
   sdt_freq_response_bind. */
typedef struct {
    int nx, nu, ny;
    /* Block-diagonal (or, for one group, Hessenberg) state matrix, nx x nx;
       B (nx x nu), C (ny x nx), D (ny x nu). */
    double *t;
    double *b;
    double *c;
    double *d;
    /* Diagonal groups (first state, size), 2 ints each; the first count used. */
    int *groups;
    int count;
    /* Closed-form groups of two states: det, trace and the sum of the
       magnitudes of T_g (for the pole test), the first pairs used. */
    double *pair_det;
    double *pair_trace;
    double *pair_size;
    int pairs;
    /* Closed-form groups of one state: the pole, the first reals used. */
    double *real_pole;
    int reals;
    /* The real ny x nu matrices of the closed forms: P of the pairs, then
       Q of the pairs, then P of the real poles (2 pairs + reals used). */
    double *terms;
    /* Magnitude below which a pivot counts as zero (j w is a pole). */
    double tiny;
    /* Work arrays of a group solve: upper-triangular factor of j w I - T
       (real and imaginary parts, nx x nx) and the solution (nx x nu). */
    double *ur;
    double *ui;
    double *xr;
    double *xi;
    /* Work space of the preparation and of an evaluation. */
    double *work;
} sdt_freq_response_t;

/* Kernel functions (defined in lib.c, status.c, lu.c, balance.c,
   hessenberg.c, schur.c, block_diagonal.c, closed_form.c,
   freq_response.c, expm.c). */

/* lib.c */
SDT_KERNEL double sdt_dot(const double *x, const double *y, int n);
SDT_KERNEL int sdt_check_step(double dt);
/* status.c */
SDT_KERNEL int sdt_status_finite(const double *x, int n);
/* lu.c */
SDT_KERNEL double sdt_lu_norm1(const double *a, int n);
SDT_KERNEL int sdt_lu_factor(double *a, int n, int *piv);
SDT_KERNEL void sdt_lu_solve_factored(const double *lu, const int *piv, int n, double *b, int k);
SDT_KERNEL void sdt_lu_solve_vector(const double *lu, const int *piv, int n, double *b);
SDT_KERNEL void sdt_lu_solve_transposed(const double *lu, const int *piv, int n, double *b);
SDT_KERNEL void sdt_lu_solve_transposed_factored(const double *lu, const int *piv, int n, double *b, int k);
SDT_KERNEL double sdt_lu_inverse_norm1_estimate(const double *lu, const int *piv, int n, double *work);
SDT_KERNEL int sdt_lu_solve_cond(double *a, int n, double *b, int k, int *piv, double *work, double *cond);
SDT_KERNEL int sdt_lu_solve(double *a, int n, double *b, int k, int *piv, double *work);
/* balance.c */
SDT_KERNEL void sdt_balance_row_major(double *a, int n, double *d);
SDT_KERNEL void sdt_balance(double *a, double *b, double *c, int nx, int nu, int ny, double *d);
/* hessenberg.c */
SDT_KERNEL void sdt_hessenberg_reduce(double *restrict h, double *restrict b, double *restrict c, int nx, int nu, int ny, double *restrict work);
/* schur.c */
SDT_KERNEL int sdt_schur_reduce(double *h, double *b, double *c, int nx, int nu, int ny);
/* block_diagonal.c */
SDT_KERNEL int sdt_block_diagonal_block_size(const double *t, int n, int i);
SDT_KERNEL int sdt_block_diagonal_split(double *t, double *b, double *c, int nx, int nu, int ny, double *x, int *groups);
/* closed_form.c */
SDT_KERNEL void sdt_closed_form_sum(const double *restrict terms, int n, const double *restrict d, const double *restrict coef, int count, int nx, int nu, int ny, double *restrict re, double *restrict im);
/* freq_response.c */
SDT_KERNEL void sdt_freq_response_bind(sdt_freq_response_t *f, int nx, int nu, int ny, double *storage, int *groups);
SDT_KERNEL void sdt_freq_response_hessenberg(sdt_freq_response_t *f, const double *a, const double *b, const double *c, const double *d);
SDT_KERNEL void sdt_freq_response_new(sdt_freq_response_t *f, const double *a, const double *b, const double *c, const double *d);
SDT_KERNEL int sdt_freq_response_eval_many(sdt_freq_response_t *f, const double *w, int n, double *re, double *im);
SDT_KERNEL int sdt_freq_response_eval(sdt_freq_response_t *f, double w, double *re, double *im);
/* expm.c */
SDT_KERNEL int sdt_expm(const double *m, int n, int lead, double *r, double *work, int *iwork);
SDT_KERNEL int sdt_zero_order_hold(const double *a, const double *b, int nx, int nu, double dt, double *ad, double *bd, double *work, int *iwork);

#endif /* SDT_RUNTIME_H */
