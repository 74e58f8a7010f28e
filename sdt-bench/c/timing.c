/* Timing driver for a generated C model (sdt-bench/src/c_timing.rs): built
   with -DSDT_MODEL=name -DSDT_HEADER='"name.h"' and linked with name.c.

   Reads from standard input: repeat, eval_repeat, the number of
   frequencies n, the NP parameter values (declaration order, SI, radians)
   and the n frequencies (rad/s). Prints one JSON object: the best time of
   `repeat` calls of NAME_freqresp_many (us per frequency, the evaluation
   at the point and every per-point setup included), the best of `repeat`
   batches of `eval_repeat` calls of NAME_eval (us per call), both
   statuses, the response (re, im: n x NY x NU) and A, B, C, D. Times are
   wall-clock (CLOCK_MONOTONIC); the machine is expected to be otherwise
   idle. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include SDT_HEADER

#define SDT_CAT2(a, b) a##b
#define SDT_CAT(a, b) SDT_CAT2(a, b)
#define M(x) SDT_CAT(SDT_MODEL, x)
#define NX M(_NX)
#define NU M(_NU)
#define NY M(_NY)
#define NP M(_NP)

typedef M(_params_t) params_t;
typedef M(_ss_t) ss_t;

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Keeps the compiler from dropping the timed calls. */
static volatile double sink;

static void print_matrix(const char *name, const double *m, int rows, int cols, int last)
{
    int i, j;
    printf("\"%s\":[", name);
    for (i = 0; i < rows; ++i) {
        printf(i ? ",[" : "[");
        for (j = 0; j < cols; ++j) {
            printf(j ? ",%.17g" : "%.17g", m[i * cols + j]);
        }
        printf("]");
    }
    printf(last ? "]" : "],");
}

int main(void)
{
    static ss_t ss;
    params_t p;
    double values[NP > 0 ? NP : 1];
    double *w, *re, *im;
    double best_fr = 1e300, best_eval = 1e300;
    long repeat, eval_repeat, r, e;
    int n, k, status_fr = 0, status_eval = 0;
    if (scanf("%ld %ld %d", &repeat, &eval_repeat, &n) != 3 || repeat < 1 || eval_repeat < 1 || n < 1) {
        fprintf(stderr, "expected: repeat eval_repeat n values[NP] w[n]\n");
        return 2;
    }
    for (k = 0; k < NP; ++k) {
        if (scanf("%lf", &values[k]) != 1) {
            fprintf(stderr, "expected %d parameter values\n", NP);
            return 2;
        }
    }
    w = malloc(sizeof(double) * (size_t)n);
    re = malloc(sizeof(double) * (size_t)n * NY * NU);
    im = malloc(sizeof(double) * (size_t)n * NY * NU);
    if (w == NULL || re == NULL || im == NULL) {
        return 2;
    }
    for (k = 0; k < n; ++k) {
        if (scanf("%lf", &w[k]) != 1) {
            fprintf(stderr, "expected %d frequencies\n", n);
            return 2;
        }
    }
    /* The parameter struct holds NP doubles in declaration order. */
    memcpy(&p, values, sizeof p);
    for (r = 0; r < repeat; ++r) {
        const double t0 = now_s();
        double t;
        status_fr = M(_freqresp_many)(&p, w, n, re, im);
        t = now_s() - t0;
        sink = re[0];
        if (t < best_fr) {
            best_fr = t;
        }
    }
    for (r = 0; r < repeat; ++r) {
        const double t0 = now_s();
        double t;
        for (e = 0; e < eval_repeat; ++e) {
            status_eval |= M(_eval)(&p, &ss);
            sink = ss.a[0][0];
        }
        t = (now_s() - t0) / (double)eval_repeat;
        if (t < best_eval) {
            best_eval = t;
        }
    }
    status_eval = M(_eval)(&p, &ss);
    printf("{\"us_per_frequency\":%.6g,\"eval_us\":%.6g,\"freqresp_status\":%d,\"eval_status\":%d,",
           best_fr / n * 1e6, best_eval * 1e6, status_fr, status_eval);
    print_matrix("re", re, n, NY * NU, 0);
    print_matrix("im", im, n, NY * NU, 0);
    print_matrix("a", &ss.a[0][0], NX, NX, 0);
    print_matrix("b", &ss.b[0][0], NX, NU, 0);
    print_matrix("c", &ss.c[0][0], NY, NX, 0);
    print_matrix("d", &ss.d[0][0], NY, NU, 1);
    printf("}\n");
    free(w);
    free(re);
    free(im);
    return 0;
}
