/* The status of a result (sdt-runtime/src/status.rs). */
#include "sdt_runtime.h"

/* SDT_NOT_FINITE if one of the n values at x is not finite (x - x is then
   NaN), else SDT_OK; one pass without early exit, in four lanes (as the
   Rust runtime's), so that it vectorises. */
SDT_KERNEL int sdt_status_finite(const double *x, int n)
{
    double lanes[4] = {0.0, 0.0, 0.0, 0.0};
    double all;
    int k, l;
    for (k = 0; k + 4 <= n; k += 4) {
        for (l = 0; l < 4; ++l) {
            /* 0 for a finite value, NaN otherwise; NaN stays. */
            lanes[l] += x[k + l] - x[k + l];
        }
    }
    all = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
    for (; k < n; ++k) {
        all += x[k] - x[k];
    }
    return all == 0.0 ? SDT_OK : SDT_NOT_FINITE;
}
