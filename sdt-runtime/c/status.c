/* The status of a result (sdt-runtime/src/status.rs). */
#include "sdt_runtime.h"

/* SDT_NOT_FINITE if one of the n values at x is not finite (x - x is then
   NaN), else SDT_OK; one pass without early exit, so that it vectorises. */
SDT_KERNEL int sdt_status_finite(const double *x, int n)
{
    int finite = 1;
    int k;
    for (k = 0; k < n; ++k) {
        finite &= x[k] - x[k] == 0.0;
    }
    return finite ? SDT_OK : SDT_NOT_FINITE;
}
