/* The helpers of the runtime crate's root (sdt-runtime/src/lib.rs). */
#include "sdt_runtime.h"

/* x . y over n entries in four partial sums, in the order of the Rust
   runtime's `dot` (which the compiler vectorises): the Hessenberg
   reduction's right update, the condition estimate's solves. */
SDT_KERNEL double sdt_dot(const double *x, const double *y, int n)
{
    double acc[4] = {0.0, 0.0, 0.0, 0.0};
    double s;
    int i, l;
    for (i = 0; i + 4 <= n; i += 4) {
        for (l = 0; l < 4; ++l) {
            acc[l] += x[i + l] * y[i + l];
        }
    }
    s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (; i < n; ++i) {
        s += x[i] * y[i];
    }
    return s;
}

/* SDT_BAD_ARGUMENT unless the step dt (s) is positive and finite. */
SDT_KERNEL int sdt_check_step(double dt)
{
    return dt > 0.0 && dt - dt == 0.0 ? SDT_OK : SDT_BAD_ARGUMENT;
}
