/* Time per call of a generated NAME_eval (A, B, C, D at a parameter point)
 * at theta = 0 and theta = 0.7 rad (m_hub = 1100 kg): the minimum over 30
 * repeats of the mean of 2000 calls (the machine may be loaded by other
 * work; the minimum is the least disturbed figure). Built against the
 * generated NAME.h / NAME.c of a model with parameters theta and m_hub:
 *
 *     gcc -std=c99 -O2 [-march=native] -I DIR -DMODEL=NAME \
 *         sdt-bench/c/eval_timing.c DIR/NAME.c -lm -o eval_timing
 */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>

#define CAT2(a, b) a##b
#define CAT(a, b) CAT2(a, b)
#define STR2(a) #a
#define STR(a) STR2(a)
#include STR(MODEL.h)

#define PARAMS CAT(MODEL, _params_t)
#define SS CAT(MODEL, _ss_t)
#define NOMINAL CAT(MODEL, _params_nominal)
#define EVAL CAT(MODEL, _eval)

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(void)
{
    static SS out;
    static const double thetas[2] = {0.0, 0.7};
    PARAMS p;
    int t, rep, k, status = 0;
    for (t = 0; t < 2; ++t) {
        double best = 1e30;
        NOMINAL(&p);
        p.theta = thetas[t];
        p.m_hub = 1100.0;
        for (rep = 0; rep < 30; ++rep) {
            const double start = now();
            double dt;
            for (k = 0; k < 2000; ++k) {
                /* the status of every call is kept: no call is dead */
                status |= EVAL(&p, &out);
            }
            dt = (now() - start) / 2000.0;
            best = dt < best ? dt : best;
        }
        printf("%-22s theta = %-4g eval %8.2f us (status %d)\n", STR(MODEL), thetas[t], best * 1e6,
               status);
    }
    return status != 0;
}
