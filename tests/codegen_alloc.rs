//! The generated `eval`, `freq_response`, `freq_response_many`,
//! `discretize` and `eval_with_sensitivities` (and its `_into`; on the
//! low-rank spacecraft and on `chaser_arm`, whose loop solve it reuses), in `f64`
//! and in `f32` for `sc_two_arrays_f32`, allocate nothing: a counting
//! global allocator (per thread)
//! sees no allocation while they run.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

#[allow(clippy::all, unused)]
mod sc_two_arrays {
    include!("../generated/rust/sc_two_arrays.rs");
}
#[allow(clippy::all, unused)]
mod sc_ten_mode_arrays {
    include!("../generated/rust/sc_ten_mode_arrays.rs");
}
#[allow(clippy::all, unused)]
mod sc_two_arrays_f32 {
    include!("../generated/rust/sc_two_arrays_f32.rs");
}
#[allow(clippy::all, unused)]
mod chaser_arm {
    include!("../generated/rust/chaser_arm.rs");
}

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations<R>(f: impl FnOnce() -> R) -> (usize, R) {
    let before = ALLOCATIONS.with(|c| c.get());
    let r = f();
    (ALLOCATIONS.with(|c| c.get()) - before, r)
}

/// Storage for the `_into` entry points of the 44-state model.
fn ss_into() -> sdt::generated::StateSpace<44, 8, 6> {
    sdt::generated::StateSpace::zeroed()
}

#[test]
fn generated_code_does_not_allocate() {
    use sc_two_arrays::{Params, ScTwoArrays};
    use sdt::generated::{Complex64, Model, Status};
    let p = Params {
        theta: 0.7,
        m_hub: 900.0,
    };
    // The counter works.
    let (n, v) = allocations(|| vec![1u8; 10]);
    assert_eq!((n, v.len()), (1, 10));
    let (n, (ss, status)) = allocations(|| ScTwoArrays::eval(&p));
    assert_eq!((n, status), (0, Status::OK));
    assert!(ss.a[0].iter().all(|x| x.is_finite()));
    let (n, (g, status)) = allocations(|| ScTwoArrays::freq_response(&p, 1.3));
    assert_eq!((n, status), (0, Status::OK));
    assert!(g[0][0].re.is_finite());
    // A few frequencies (Hessenberg form) and many (block-diagonal form).
    let w: [f64; 40] = core::array::from_fn(|k| 0.1 * 1.2f64.powi(k as i32));
    let mut out = [[[Complex64::new(0.0, 0.0); 8]; 6]; 40];
    assert!((3..=40).contains(&sdt::generated::BLOCK_DIAGONAL_FROM));
    for k in [3, 40] {
        let (n, status) =
            allocations(|| ScTwoArrays::freq_response_many(&p, &w[..k], &mut out[..k]));
        assert_eq!((n, status), (0, Status::OK));
    }
    let (n, (_, status)) = allocations(|| ScTwoArrays::discretize(&p, 0.01));
    assert_eq!((n, status), (0, Status::OK));
    let (n, (_, dss, status)) = allocations(|| ScTwoArrays::eval_with_sensitivities(&p));
    assert_eq!((n, status), (0, Status::OK));
    assert!(dss[0].a.as_flattened().iter().any(|&x| x != 0.0));
    // The 44-state spacecraft.
    use sc_ten_mode_arrays::ScTenModeArrays;
    let p = sc_ten_mode_arrays::Params {
        theta: -1.2,
        m_hub: 1100.0,
    };
    let (n, (ss, status)) = allocations(|| ScTenModeArrays::eval(&p));
    assert_eq!((n, status), (0, Status::OK));
    assert!(ss.a[43].iter().all(|x| x.is_finite()));
    let (n, status) = allocations(|| ScTenModeArrays::freq_response_many(&p, &w, &mut out));
    assert_eq!((n, status), (0, Status::OK));
    let (n, (_, status)) = allocations(|| ScTenModeArrays::discretize(&p, 0.01));
    assert_eq!((n, status), (0, Status::OK));
    let (n, (_, _, status)) = allocations(|| ScTenModeArrays::eval_with_sensitivities(&p));
    assert_eq!((n, status), (0, Status::OK));
    let mut dout = [sdt::generated::StateSpace::zeroed(); 2];
    let (n, status) = allocations(|| {
        ScTenModeArrays::eval_with_sensitivities_into(&p, &mut ss_into(), &mut dout)
    });
    assert_eq!((n, status), (0, Status::OK));
    assert!(dout[1].a.as_flattened().iter().any(|&x| x != 0.0));
    let q = chaser_arm::Params::nominal();
    let (n, (_, status)) = allocations(|| chaser_arm::ChaserArm::eval(&q));
    assert_eq!((n, status), (0, Status::OK));
    // The sensitivities that reuse eval's loop solve (a group of 96
    // coupled occurrences; the spacecraft's above use the low-rank eval).
    let (n, (_, dq, status)) = allocations(|| chaser_arm::ChaserArm::eval_with_sensitivities(&q));
    assert_eq!((n, status), (0, Status::OK));
    assert!(dq
        .iter()
        .any(|d| d.d.as_flattened().iter().any(|&x| x != 0.0)));
    // Single precision (`--precision f32`, `sdt_runtime::f32`).
    use sc_two_arrays_f32::ScTwoArrays as ScTwoArrays32;
    use sdt::runtime::f32::{Complex32, GeneratedModel as _};
    let q = sc_two_arrays_f32::Params::nominal();
    let (n, (_, status)) = allocations(|| ScTwoArrays32::eval(&q));
    assert_eq!((n, status), (0, Status::OK));
    let (n, (_, status)) = allocations(|| ScTwoArrays32::freq_response(&q, 1.3));
    assert_eq!((n, status), (0, Status::OK));
    let w32: [f32; 40] = core::array::from_fn(|k| 0.1 * 1.2f32.powi(k as i32));
    let mut out32 = [[[Complex32::new(0.0, 0.0); 8]; 6]; 40];
    for k in [3, 40] {
        let (n, status) =
            allocations(|| ScTwoArrays32::freq_response_many(&q, &w32[..k], &mut out32[..k]));
        assert_eq!((n, status), (0, Status::OK));
    }
    let (n, (_, status)) = allocations(|| ScTwoArrays32::discretize(&q, 0.01));
    assert_eq!((n, status), (0, Status::OK));
}
