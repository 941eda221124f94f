/* Times one CasADi-generated C function (see gen.py).
 *
 *   cc -O3 -march=native -include ROBOT_rnea.h -DFN=ROBOT_rnea bench.c ROBOT_rnea.c -lm
 *   ./a.out [--iters N] [--reps R]
 *
 * Draws 256 random inputs (uniform in [-1, 1]) and runs REPS repetitions of ITERS calls of FN,
 * cycling through them (defaults 32 and 20000). Prints the best and the median repetition's
 * mean ns per call as one JSON line. The first output entry of every call is summed into a
 * volatile sink so the work cannot be dropped. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define STR_(a) #a
#define STR(a) STR_(a)

enum { STATES = 256 }; /* power of two: index with a mask */

static volatile double sink;

static double now_ns(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return 1e9 * (double)t.tv_sec + (double)t.tv_nsec;
}

static int by_value(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static casadi_int nnz(const casadi_int *sp) { return sp[2 + sp[1]]; } /* colind[ncol] */

int main(int argc, char **argv) {
  long iters = 32;
  int reps = 20000;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!strcmp(argv[i], "--iters")) iters = atol(argv[i + 1]);
    else if (!strcmp(argv[i], "--reps")) reps = atoi(argv[i + 1]);
  }
  if (iters <= 0 || reps <= 0) return fprintf(stderr, "bench: bad --iters or --reps\n"), 2;

  casadi_int sz_arg, sz_res, sz_iw, sz_w;
  CAT(FN, _work)(&sz_arg, &sz_res, &sz_iw, &sz_w);
  casadi_int n_in = CAT(FN, _n_in)(), n_out = CAT(FN, _n_out)();
  casadi_int in_len = 0, out_len = 0;
  for (casadi_int i = 0; i < n_in; ++i) in_len += nnz(CAT(FN, _sparsity_in)(i));
  for (casadi_int i = 0; i < n_out; ++i) out_len += nnz(CAT(FN, _sparsity_out)(i));

  double *in = malloc(sizeof(double) * STATES * in_len), *out = malloc(sizeof(double) * out_len);
  double *w = malloc(sizeof(double) * (sz_w + 1));
  casadi_int *iw = malloc(sizeof(casadi_int) * (sz_iw + 1));
  const double **arg = malloc(sizeof(double *) * sz_arg * STATES);
  double **res = malloc(sizeof(double *) * sz_res);

  unsigned long long s = 12345; /* xorshift64 */
  for (casadi_int k = 0; k < STATES * in_len; ++k) {
    s ^= s << 13, s ^= s >> 7, s ^= s << 17;
    in[k] = 2.0 * (double)(s >> 11) / 9007199254740992.0 - 1.0;
  }
  for (int k = 0; k < STATES; ++k) {
    const double *p = in + k * in_len;
    for (casadi_int i = 0; i < n_in; ++i) {
      arg[k * sz_arg + i] = p;
      p += nnz(CAT(FN, _sparsity_in)(i));
    }
  }
  double *p = out;
  for (casadi_int i = 0; i < n_out; ++i) {
    res[i] = p;
    p += nnz(CAT(FN, _sparsity_out)(i));
  }

  for (long i = 0; i < 4 * STATES; ++i) FN(arg + (i & (STATES - 1)) * sz_arg, res, iw, w, 0);
  double *ns = malloc(sizeof(double) * reps);
  long i = 0;
  for (int r = 0; r < reps; ++r) {
    double t0 = now_ns();
    for (long n = 0; n < iters; ++n, ++i) {
      FN(arg + (i & (STATES - 1)) * sz_arg, res, iw, w, 0);
      sink = sink + out[0];
    }
    ns[r] = (now_ns() - t0) / (double)iters;
  }
  qsort(ns, reps, sizeof(double), by_value);
  printf("{\"function\": \"%s\", \"ns\": %.1f, \"median_ns\": %.1f, \"inputs\": %lld, "
         "\"outputs\": %lld, \"iters\": %ld, \"reps\": %d, \"states\": %d}\n",
         STR(FN), ns[0], ns[reps / 2], (long long)in_len, (long long)out_len, iters, reps, STATES);
  return 0;
}
