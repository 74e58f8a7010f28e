//! The C99 kernels of the runtime, as text for the C code generator
//! (`sdt codegen --lang c`): one file per module of this crate, in
//! `sdt-runtime/c/`, with the same functions under the same names and the
//! same algorithms, in the same order of operations and with the same
//! constants. Sizes are arguments (`int`), matrices row-major `double`
//! arrays, and the work space a kernel needs is passed in (sized by the
//! `SDT_*_WORK` macros of `sdt_runtime.h`), so one copy of the kernels
//! serves models of every size.
//!
//! The generator emits the functions a model uses into its `.c` file
//! (`static`), or, with the shared runtime, every kernel once into
//! `sdt_runtime.h` / `sdt_runtime.c` next to the model files. Each file
//! also compiles on its own against [`HEADER`] with
//! `gcc -std=c99 -Wall -Wextra -Werror -pedantic` (tests/c_kernels.rs
//! builds them and compares them with the Rust kernels).
//!
//! Names: `sdt_<function>` when the Rust name already says the module,
//! else `sdt_<module>_<function>`.
//!
//! | Rust | C |
//! |---|---|
//! | `dot` | `sdt_dot` (lib.c) |
//! | `check_step` | `sdt_check_step` (lib.c) |
//! | `Status::finite` | `sdt_status_finite` (status.c) |
//! | `lu::norm1` | `sdt_lu_norm1` |
//! | `lu::lu_factor` | `sdt_lu_factor` |
//! | `lu::lu_solve_factored` | `sdt_lu_solve_factored` |
//! | `lu::lu_solve_vector` | `sdt_lu_solve_vector` |
//! | `lu::lu_solve_transposed` | `sdt_lu_solve_transposed` |
//! | `lu::lu_solve_transposed_factored` | `sdt_lu_solve_transposed_factored` |
//! | `lu::vector_norm1` | `sdt_lu_vector_norm1` |
//! | `lu::argmax_abs` | `sdt_lu_argmax_abs` |
//! | `lu::inverse_norm1_estimate` | `sdt_lu_inverse_norm1_estimate` |
//! | `lu::lu_solve_cond` | `sdt_lu_solve_cond` |
//! | `lu::lu_solve` | `sdt_lu_solve` |
//! | `balance::balance` | `sdt_balance` |
//! | `balance::balance_row_major` | `sdt_balance_row_major` |
//! | `balance::factor` | `sdt_balance_factor` |
//! | `hessenberg::reduce` | `sdt_hessenberg_reduce` |
//! | `schur::reduce` | `sdt_schur_reduce` |
//! | `schur::deflation_point` | `sdt_schur_deflation_point` |
//! | `schur::shifts` | `sdt_schur_shifts` |
//! | `schur::start_of_bulge` | `sdt_schur_start_of_bulge` |
//! | `schur::chase_bulge` | `sdt_schur_chase_bulge` |
//! | `schur::reflector` | `sdt_schur_reflector` |
//! | `block_diagonal::block_size` | `sdt_block_diagonal_block_size` |
//! | `block_diagonal::split` | `sdt_block_diagonal_split` |
//! | `block_diagonal::solve_coupling` | `sdt_block_diagonal_solve_coupling` |
//! | `block_diagonal::small_sylvester` | `sdt_block_diagonal_small_sylvester` |
//! | `block_diagonal::apply` | `sdt_block_diagonal_apply` |
//! | `closed_form::sum` (`portable`) | `sdt_closed_form_sum` |
//! | `FreqResponse` | `sdt_freq_response_t` (storage bound by `sdt_freq_response_bind`) |
//! | `FreqResponse::hessenberg` | `sdt_freq_response_hessenberg` |
//! | `FreqResponse::new` | `sdt_freq_response_new` |
//! | `FreqResponse::prepare_closed_forms` | `sdt_freq_response_prepare_closed_forms` |
//! | `FreqResponse::eval` | `sdt_freq_response_eval` |
//! | `FreqResponse::eval_many` | `sdt_freq_response_eval_many` |
//! | `FreqResponse::coefficients` | `sdt_freq_response_coefficients` |
//! | `FreqResponse::add_solved_groups` | `sdt_freq_response_add_solved_groups` |
//! | `FreqResponse::solve_group` | `sdt_freq_response_solve_group` |
//! | `freq_response::is_pole` | `sdt_freq_response_is_pole` |
//! | `freq_response::tiny` | `sdt_freq_response_tiny` |
//! | `expm::matmul` | `sdt_expm_matmul` |
//! | `expm::expm` | `sdt_expm` |
//! | `expm::zero_order_hold` | `sdt_zero_order_hold` |
//!
//! In single precision (`sdt codegen --precision f32`), [`HEADER_F32`]
//! and [`KERNELS_F32`] are the same files instantiated at build time by
//! the token map of [`instantiate`](crate::instantiate) (`double` ->
//! `float`, `sdt_` -> `sdt_f32_`, `SDT_` -> `SDT_F32_`, `fabs` -> `fabsf`,
//! `DBL_EPSILON` -> `FLT_EPSILON`, literals rounded and `f`-suffixed, the
//! condition limit [`instantiate::CONDITION_LIMIT_F32`](crate::instantiate::CONDITION_LIMIT_F32)):
//! `sdt_f32_lu_solve`, ... in `sdt_f32_runtime.h`, so that both
//! precisions link into one program.
//!
//! Not in C: `FreqResponse::groups` (a Rust accessor), the AVX2 + FMA
//! form of `closed_form::sum` (the C is the portable loop, which the C
//! compiler vectorises for its target), `axpy` and `scatter_add` (the
//! generated `eval` writes its own loops), `sqrt` and `tan` (`<math.h>`).

/// One C kernel file: the Rust module it mirrors and its text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CKernel {
    /// File name in `sdt-runtime/c/` (`lu.c`).
    pub file: &'static str,
    /// The text of the file; it starts with `#include "sdt_runtime.h"`
    /// after its comment.
    pub text: &'static str,
}

/// `sdt_runtime.h`: the status bits, the work-space sizes, the
/// frequency-response type and the declarations of the kernels.
pub const HEADER: &str = include_str!("../c/sdt_runtime.h");

/// The kernel files, each after the files whose functions it calls.
pub const KERNELS: [CKernel; 10] = [
    CKernel {
        file: "lib.c",
        text: include_str!("../c/lib.c"),
    },
    CKernel {
        file: "status.c",
        text: include_str!("../c/status.c"),
    },
    CKernel {
        file: "lu.c",
        text: include_str!("../c/lu.c"),
    },
    CKernel {
        file: "balance.c",
        text: include_str!("../c/balance.c"),
    },
    CKernel {
        file: "hessenberg.c",
        text: include_str!("../c/hessenberg.c"),
    },
    CKernel {
        file: "schur.c",
        text: include_str!("../c/schur.c"),
    },
    CKernel {
        file: "block_diagonal.c",
        text: include_str!("../c/block_diagonal.c"),
    },
    CKernel {
        file: "closed_form.c",
        text: include_str!("../c/closed_form.c"),
    },
    CKernel {
        file: "freq_response.c",
        text: include_str!("../c/freq_response.c"),
    },
    CKernel {
        file: "expm.c",
        text: include_str!("../c/expm.c"),
    },
];

/// [`HEADER`] in single precision (`sdt_f32_runtime.h`).
pub const HEADER_F32: &str = include_str!(concat!(env!("OUT_DIR"), "/c_f32/sdt_runtime.h"));

/// [`KERNELS`] in single precision, the same files in the same order.
pub const KERNELS_F32: [CKernel; 10] = [
    CKernel {
        file: "lib.c",
        text: include_str!(concat!(env!("OUT_DIR"), "/c_f32/lib.c")),
    },
    CKernel {
        file: "status.c",
        text: include_str!(concat!(env!("OUT_DIR"), "/c_f32/status.c")),
    },
    CKernel {
        file: "lu.c",
        text: include_str!(concat!(env!("OUT_DIR"), "/c_f32/lu.c")),
    },
    CKernel {
        file: "balance.c",
        text: include_str!(concat!(env!("OUT_DIR"), "/c_f32/balance.c")),
    },
    CKernel {
        file: "hessenberg.c",
        text: include_str!(concat!(env!("OUT_DIR"), "/c_f32/hessenberg.c")),
    },
    CKernel {
        file: "schur.c",
        text: include_str!(concat!(env!("OUT_DIR"), "/c_f32/schur.c")),
    },
    CKernel {
        file: "block_diagonal.c",
        text: include_str!(concat!(env!("OUT_DIR"), "/c_f32/block_diagonal.c")),
    },
    CKernel {
        file: "closed_form.c",
        text: include_str!(concat!(env!("OUT_DIR"), "/c_f32/closed_form.c")),
    },
    CKernel {
        file: "freq_response.c",
        text: include_str!(concat!(env!("OUT_DIR"), "/c_f32/freq_response.c")),
    },
    CKernel {
        file: "expm.c",
        text: include_str!(concat!(env!("OUT_DIR"), "/c_f32/expm.c")),
    },
];
