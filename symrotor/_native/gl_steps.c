/* symrotor: 2-stage Gauss-Legendre steps of a small dense time-varying system
 *     M(t) y'' + Cs(t) y' + K(t) y = F(t),
 * each matrix the constant part plus a weighted sum of fixed parts (the weights given at the
 * two stage times of every step). The stage slopes of y are eliminated, so each step solves one
 * system of 2n for the stage accelerations kv (symrotor/transient/integrate.py explains it):
 *     sum_j [delta_ij M_i + h a_ij Cs_i + h^2 (a^2)_ij K_i] kv_j = F_i - Cs_i v - K_i (y + c_i h v).
 * Hand-written, not generated: the Python loop over steps costs ~30 us a step in numpy calls,
 * this ~n^3 flops. Built and loaded by symrotor/transient/native_steps.py.
 */
#include <math.h>
#include <string.h>
#include <stddef.h>

/* LU with partial pivoting of the n x n row-major a, in place (rows swapped whole). */
static int lu(int n, double *a, int *piv)
{
    for (int k = 0; k < n; k++) {
        int p = k;
        double best = fabs(a[(size_t)k * n + k]);
        for (int i = k + 1; i < n; i++) {
            double v = fabs(a[(size_t)i * n + k]);
            if (v > best) { best = v; p = i; }
        }
        piv[k] = p;
        if (!(best > 0.0)) return -1;
        if (p != k) {
            double *rk = a + (size_t)k * n, *rp = a + (size_t)p * n;
            for (int j = 0; j < n; j++) { double t = rk[j]; rk[j] = rp[j]; rp[j] = t; }
        }
        const double *rk = a + (size_t)k * n;
        double inv = 1.0 / rk[k];
        for (int i = k + 1; i < n; i++) {
            double *ri = a + (size_t)i * n;
            double l = ri[k] * inv;
            ri[k] = l;
            if (l != 0.0)
                for (int j = k + 1; j < n; j++) ri[j] -= l * rk[j];
        }
    }
    return 0;
}

static void lu_solve(int n, const double *a, const int *piv, double *b)
{
    for (int k = 0; k < n; k++) {
        int p = piv[k];
        if (p != k) { double t = b[k]; b[k] = b[p]; b[p] = t; }
    }
    for (int i = 0; i < n; i++) {
        const double *ri = a + (size_t)i * n;
        double s = b[i];
        for (int j = 0; j < i; j++) s -= ri[j] * b[j];
        b[i] = s;
    }
    for (int i = n - 1; i >= 0; i--) {
        const double *ri = a + (size_t)i * n;
        double s = b[i];
        for (int j = i + 1; j < n; j++) s -= ri[j] * b[j];
        b[i] = s / ri[i];
    }
}

/* n coordinates, np parts, nsteps steps of h [s].
 * base (3, n, n): the constant parts of M, Cs, K; parts (np, n, n);
 * w (nsteps, 2, 3, np): each part's weight in M, Cs, K at the two stage times;
 * f (nsteps, 2, n): the loads there; x (2n): [y; y'] in, the last state out;
 * out (nsteps, 2n): the state after each step; work: 10 n^2 + 4 n doubles; piv: 2n ints.
 * Returns 0, or the 1-based step whose stage matrix is singular. */
int symrotor_gl_steps(int n, int np, int nsteps, double h, const double *base, const double *parts,
                      const double *w, const double *f, double *x, double *out, double *work, int *piv)
{
    const double r3 = sqrt(3.0);
    const double a[2][2] = {{0.25, 0.25 - r3 / 6.0}, {0.25 + r3 / 6.0, 0.25}};
    const double c[2] = {0.5 - r3 / 6.0, 0.5 + r3 / 6.0};
    double a2[2][2], colsum[2];
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) a2[i][j] = a[i][0] * a[0][j] + a[i][1] * a[1][j];
    for (int j = 0; j < 2; j++) colsum[j] = a[0][j] + a[1][j];

    const size_t nn = (size_t)n * n;
    const int n2 = 2 * n;
    double *mat = work;              /* 2 stages x (M, Cs, K) */
    double *B = mat + 6 * nn;        /* 2n x 2n */
    double *rhs = B + 4 * nn;        /* 2n */
    double *u = rhs + n2;            /* y + c_i h v */
    double *y = x, *v = x + n;

    for (int s = 0; s < nsteps; s++) {
        for (int i = 0; i < 2; i++)
            for (int g = 0; g < 3; g++) {
                double *X = mat + (size_t)(i * 3 + g) * nn;
                memcpy(X, base + (size_t)g * nn, nn * sizeof(double));
                const double *ws = w + (((size_t)s * 2 + i) * 3 + g) * (size_t)np;
                for (int p = 0; p < np; p++) {
                    const double wp = ws[p];
                    if (wp == 0.0) continue;
                    const double *P = parts + (size_t)p * nn;
                    for (size_t k = 0; k < nn; k++) X[k] += wp * P[k];
                }
            }
        for (int i = 0; i < 2; i++) {
            const double *M = mat + (size_t)(i * 3) * nn, *Cs = M + nn, *K = M + 2 * nn;
            for (int j = 0; j < 2; j++) {
                const double ca = h * a[i][j], ck = h * h * a2[i][j];
                for (int r = 0; r < n; r++) {
                    double *row = B + (size_t)(i * n + r) * n2 + (size_t)j * n;
                    const double *cr = Cs + (size_t)r * n, *kr = K + (size_t)r * n, *mr = M + (size_t)r * n;
                    if (i == j)
                        for (int q = 0; q < n; q++) row[q] = mr[q] + ca * cr[q] + ck * kr[q];
                    else
                        for (int q = 0; q < n; q++) row[q] = ca * cr[q] + ck * kr[q];
                }
            }
            for (int q = 0; q < n; q++) u[q] = y[q] + c[i] * h * v[q];
            const double *fi = f + ((size_t)s * 2 + i) * n;
            for (int r = 0; r < n; r++) {
                const double *cr = Cs + (size_t)r * n, *kr = K + (size_t)r * n;
                double sum = fi[r];
                for (int q = 0; q < n; q++) sum -= cr[q] * v[q] + kr[q] * u[q];
                rhs[i * n + r] = sum;
            }
        }
        if (lu(n2, B, piv)) return s + 1;
        lu_solve(n2, B, piv, rhs);
        for (int q = 0; q < n; q++) {
            const double k1 = rhs[q], k2 = rhs[n + q];
            y[q] += h * v[q] + 0.5 * h * h * (colsum[0] * k1 + colsum[1] * k2);
            v[q] += 0.5 * h * (k1 + k2);
        }
        memcpy(out + (size_t)s * n2, x, (size_t)n2 * sizeof(double));
    }
    return 0;
}
