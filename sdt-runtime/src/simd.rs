//! Run-time detection of the vector instructions the kernels are also
//! compiled for (`no_std`: `cpuid` and `xgetbv` directly, the answer cached).

use core::sync::atomic::{AtomicU8, Ordering};

/// 0: not asked yet, 1: absent, 2: present.
static AVX2_FMA: AtomicU8 = AtomicU8::new(0);

/// AVX2 and FMA are supported by the processor and enabled by the
/// operating system (XSAVE with the SSE and AVX state in `XCR0`).
#[cfg(target_arch = "x86_64")]
pub(crate) fn has_avx2_fma() -> bool {
    match AVX2_FMA.load(Ordering::Relaxed) {
        0 => {
            let present = detect();
            AVX2_FMA.store(if present { 2 } else { 1 }, Ordering::Relaxed);
            present
        }
        v => v == 2,
    }
}

#[cfg(target_arch = "x86_64")]
#[allow(unused_unsafe)]
fn detect() -> bool {
    use core::arch::x86_64::{__cpuid, __cpuid_count, _xgetbv};
    // SAFETY: cpuid exists on every x86_64 processor.
    let leaf1 = unsafe { __cpuid(1) };
    let fma = leaf1.ecx & (1 << 12) != 0;
    let osxsave = leaf1.ecx & (1 << 27) != 0;
    let avx = leaf1.ecx & (1 << 28) != 0;
    if !(fma && osxsave && avx) {
        return false;
    }
    // SAFETY: OSXSAVE is set, so xgetbv is available.
    let xcr0 = unsafe { _xgetbv(0) };
    if xcr0 & 0b110 != 0b110 {
        return false;
    }
    // SAFETY: as above; leaf 7 exists when its subleaf query is valid.
    let max_leaf = unsafe { __cpuid(0) }.eax;
    max_leaf >= 7 && unsafe { __cpuid_count(7, 0) }.ebx & (1 << 5) != 0
}
