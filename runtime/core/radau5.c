/* Radau IIA (order 5, three stages, L-stable) with adaptive steps, after Hairer & Wanner's RADAU5
 * (Solving ODEs II, section IV.8), for x' = f(t, x) with x = (q, qd, w):
 *   q' = qd,  qd' = g(t, q, qd),  w' = P(t, q, qd)   (w does not feed back).
 * The Jacobian is J = [[0, I, 0], [A, B, 0], [Pq, Pv, 0]], so each stage system (c I - J) d = r of size
 * 2 nq + nw condenses to (c^2 I - c B - A) dq = r_qd + (c I - B) r_q of size nq, then dqd = c dq - r_q and
 * dw = (r_w + Pq dq + Pv dqd) / c: the same Newton iterates as the full system, from LU factors of
 * a quarter of the size.
 *
 * f and J come from CasADi-generated C linked into the same library: radau_act(t) -> (l, v, a), the
 * actuation profile, then radau_ode(x, l, v, a, p) -> x' and radau_jac(x, l, v, a, p) -> dense dx'/dx, the
 * model's. The whole integration over an output grid is one call of radau5_solve.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef long long int cs_int;
#define CS_FUNCTION(f)                                                                  \
  int f(const double** arg, double** res, cs_int* iw, double* w, int mem);             \
  int f##_work(cs_int* sz_arg, cs_int* sz_res, cs_int* sz_iw, cs_int* sz_w);          \
  const cs_int* f##_sparsity_out(cs_int i);
CS_FUNCTION(radau_act)
CS_FUNCTION(radau_ode)
CS_FUNCTION(radau_jac)

enum { RAD_OK = 0, RAD_MAX_STEPS = 1, RAD_SMALL_STEP = 2, RAD_SINGULAR = 3, RAD_EVAL = 4, RAD_INPUT = 5 };
enum { ST_STEPS, ST_ACCEPTED, ST_REJECTED, ST_JAC, ST_LU, ST_RHS, ST_NEWTON, ST_SOLVES, ST_NEWTON_FAIL, ST_N };
/* opt[] layout (Python's radau.py builds it) */
enum { O_RTOL, O_ATOL, O_HMAX, O_H0, O_MAX_STEPS, O_THET, O_NIT, O_COEF };

typedef struct {
  int nq, nw, n;
  int m;                                                     /* actuators: l, v, a each of size m */
  const double* p;
  double *l, *v, *a;
  const double** arg; double** res; cs_int* iw; double* w;   /* CasADi work */
  double *J, *M1, *scal, *fx, *z, *f, *dz, *tmp, *cont, *ya, *yb, *yc;  /* J column-major n x n; z, f, dz: 3 n; scal inverse */
  double *f3, *z3;  /* f at the last Newton iterate's stage 3, and that z3 */
  double *M2, *cr;  /* M2: real parts, then imaginary parts; cr: a complex vector, likewise */
  int *piv1, *piv2;
  double T[9], TI[9], u1, alph, beta, c1, c2, dd[3];
  double rtol, atol, hmax, thet, fnewt;
  int nit;
  long long st[ST_N];
} Rad;

/* ---------------------------------------------------------------- function evaluations */

static int actuate(Rad* r, double t) {
  r->arg[0] = &t; r->res[0] = r->l; r->res[1] = r->v; r->res[2] = r->a;
  if (radau_act(r->arg, r->res, r->iw, r->w, 0)) return RAD_EVAL;
  r->arg[0] = 0; r->arg[1] = r->l; r->arg[2] = r->v; r->arg[3] = r->a; r->arg[4] = r->p;
  return RAD_OK;
}

static int rhs(Rad* r, double t, const double* x, double* out) {
  r->st[ST_RHS]++;
  if (actuate(r, t)) return RAD_EVAL;
  r->arg[0] = x; r->res[0] = out;
  if (radau_ode(r->arg, r->res, r->iw, r->w, 0)) return RAD_EVAL;
  for (int i = 0; i < r->n; ++i) if (!isfinite(out[i])) return RAD_EVAL;
  return RAD_OK;
}

static int jac(Rad* r, double t, const double* x) {
  r->st[ST_JAC]++;
  if (actuate(r, t)) return RAD_EVAL;
  r->arg[0] = x; r->res[0] = r->J;
  return radau_jac(r->arg, r->res, r->iw, r->w, 0) ? RAD_EVAL : RAD_OK;
}

/* ---------------------------------------------------------------- dense LU, partial pivoting, row-major
 * Hand-written: CasADi ships LAPACK only inside a plugin and this machine has no system LAPACK; at this size
 * it loses nothing: one real and one complex dense factorisation at nq = 42 take 122 us on this project's 2 GHz
 * Xeon at gcc -O3, 62 us with -march=native (as radau.py compiles it), OpenBLAS's dgetrf + zgetrf about 125 us
 * (scipy's lu_factor, one thread, less its call overhead). */

static int lu_real(double* a, int n, int* piv) {
  for (int k = 0; k < n; ++k) {
    int m = k;
    for (int i = k + 1; i < n; ++i) if (fabs(a[i * n + k]) > fabs(a[m * n + k])) m = i;
    piv[k] = m;
    if (a[m * n + k] == 0.0) return 1;
    if (m != k) for (int j = 0; j < n; ++j) { double s = a[k * n + j]; a[k * n + j] = a[m * n + j]; a[m * n + j] = s; }
    double inv = 1.0 / a[k * n + k];
    for (int i = k + 1; i < n; ++i) {
      double l = a[i * n + k] *= inv;
      if (l != 0.0) for (int j = k + 1; j < n; ++j) a[i * n + j] -= l * a[k * n + j];
    }
  }
  return 0;
}

/* all the row interchanges first, then L: the factorisation swapped whole rows, multipliers included */
static void lu_real_solve(const double* a, int n, const int* piv, double* b) {
  for (int k = 0; k < n; ++k)
    if (piv[k] != k) { double s = b[k]; b[k] = b[piv[k]]; b[piv[k]] = s; }
  for (int k = 0; k < n; ++k)
    for (int i = k + 1; i < n; ++i) b[i] -= a[i * n + k] * b[k];
  for (int k = n - 1; k >= 0; --k) {
    double s = b[k];
    for (int j = k + 1; j < n; ++j) s -= a[k * n + j] * b[j];
    b[k] = s / a[k * n + k];
  }
}

/* complex LU on split real and imaginary parts (ar, ai): the row updates then vectorise, and no
 * __muldc3 calls; measured 71 -> 45 us per pair at nq = 42 (gcc -O2). Pivoting by |re| + |im|. */
static int lu_cplx(double* ar, double* ai, int n, int* piv) {
  for (int k = 0; k < n; ++k) {
    int m = k;
    double best = fabs(ar[k * n + k]) + fabs(ai[k * n + k]);
    for (int i = k + 1; i < n; ++i) {
      double v = fabs(ar[i * n + k]) + fabs(ai[i * n + k]);
      if (v > best) { best = v; m = i; }
    }
    piv[k] = m;
    if (best == 0.0) return 1;
    if (m != k)
      for (int j = 0; j < n; ++j) {
        double s = ar[k * n + j]; ar[k * n + j] = ar[m * n + j]; ar[m * n + j] = s;
        s = ai[k * n + j]; ai[k * n + j] = ai[m * n + j]; ai[m * n + j] = s;
      }
    double pr = ar[k * n + k], pi = ai[k * n + k], d = pr * pr + pi * pi, ir = pr / d, ii = -pi / d;
    for (int i = k + 1; i < n; ++i) {
      double xr = ar[i * n + k], xi = ai[i * n + k], lr = xr * ir - xi * ii, li = xr * ii + xi * ir;
      ar[i * n + k] = lr; ai[i * n + k] = li;
      if (lr == 0.0 && li == 0.0) continue;
      double *rr = ar + i * n, *ri = ai + i * n;
      const double *kr = ar + k * n, *ki = ai + k * n;
      for (int j = k + 1; j < n; ++j) {
        rr[j] -= lr * kr[j] - li * ki[j];
        ri[j] -= lr * ki[j] + li * kr[j];
      }
    }
  }
  return 0;
}

static void lu_cplx_solve(const double* ar, const double* ai, int n, const int* piv, double* br, double* bi) {
  for (int k = 0; k < n; ++k)
    if (piv[k] != k) {
      double s = br[k]; br[k] = br[piv[k]]; br[piv[k]] = s;
      s = bi[k]; bi[k] = bi[piv[k]]; bi[piv[k]] = s;
    }
  for (int k = 0; k < n; ++k) {
    for (int i = k + 1; i < n; ++i) {
      double lr = ar[i * n + k], li = ai[i * n + k];
      br[i] -= lr * br[k] - li * bi[k];
      bi[i] -= lr * bi[k] + li * br[k];
    }
  }
  for (int k = n - 1; k >= 0; --k) {
    double sr = br[k], si = bi[k];
    for (int j = k + 1; j < n; ++j) {
      sr -= ar[k * n + j] * br[j] - ai[k * n + j] * bi[j];
      si -= ar[k * n + j] * bi[j] + ai[k * n + j] * br[j];
    }
    double pr = ar[k * n + k], pi = ai[k * n + k], d = pr * pr + pi * pi;
    br[k] = (sr * pr + si * pi) / d;
    bi[k] = (si * pr - sr * pi) / d;
  }
}

/* ---------------------------------------------------------------- condensed stage systems */

#define JA(r, i, j) ((r)->J[(size_t)((r)->nq + (i)) + (size_t)(j) * (r)->n])            /* d qdd / d q  */
#define JB(r, i, j) ((r)->J[(size_t)((r)->nq + (i)) + (size_t)((r)->nq + (j)) * (r)->n]) /* d qdd / d qd */
#define JP(r, k, j) ((r)->J[(size_t)(2 * (r)->nq + (k)) + (size_t)(j) * (r)->n])         /* d w' / d (q, qd) */

/* c^2 I - c B - A for the real c = u1 / h and the complex c = (alph + i beta) / h, factorised */
static int decompose(Rad* r, double h) {
  int nq = r->nq;
  double c = r->u1 / h, cr = r->alph / h, ci = r->beta / h;
  for (int i = 0; i < nq; ++i)
    for (int j = 0; j < nq; ++j) {
      double a = JA(r, i, j), b = JB(r, i, j), d = (i == j);
      r->M1[i * nq + j] = c * c * d - c * b - a;
      r->M2[i * nq + j] = (cr * cr - ci * ci) * d - cr * b - a;
      r->M2[nq * nq + i * nq + j] = 2 * cr * ci * d - ci * b;
    }
  r->st[ST_LU]++;
  return lu_real(r->M1, nq, r->piv1) || lu_cplx(r->M2, r->M2 + nq * nq, nq, r->piv2);
}

/* (c I - J) d = b in place, c = u1 / h */
static void solve_real(Rad* r, double h, double* b) {
  int nq = r->nq;
  double c = r->u1 / h, *q = b, *v = b + nq, *w = b + 2 * nq, *t = r->tmp;
  for (int i = 0; i < nq; ++i) {
    double s = v[i] + c * q[i];
    for (int j = 0; j < nq; ++j) s -= JB(r, i, j) * q[j];
    t[i] = s;
  }
  lu_real_solve(r->M1, nq, r->piv1, t);
  for (int i = 0; i < nq; ++i) { v[i] = c * t[i] - q[i]; q[i] = t[i]; }
  for (int k = 0; k < r->nw; ++k) {
    double s = w[k];
    for (int j = 0; j < nq; ++j) s += JP(r, k, j) * q[j] + JP(r, k, nq + j) * v[j];
    w[k] = s / c;
  }
}

/* ((alph + i beta) / h I - J) (d2 + i d3) = b2 + i b3 in place */
static void solve_cplx(Rad* r, double h, double* b2, double* b3) {
  int nq = r->nq;
  double cr = r->alph / h, ci = r->beta / h, *tr = r->cr, *ti = r->cr + nq;
  double *qr = b2, *qi = b3, *vr = b2 + nq, *vi = b3 + nq;
  for (int i = 0; i < nq; ++i) {
    double sr = vr[i] + cr * qr[i] - ci * qi[i], si = vi[i] + cr * qi[i] + ci * qr[i];
    for (int j = 0; j < nq; ++j) { sr -= JB(r, i, j) * qr[j]; si -= JB(r, i, j) * qi[j]; }
    tr[i] = sr; ti[i] = si;
  }
  lu_cplx_solve(r->M2, r->M2 + nq * nq, nq, r->piv2, tr, ti);
  for (int i = 0; i < nq; ++i) {
    double ur = cr * tr[i] - ci * ti[i] - qr[i], ui = cr * ti[i] + ci * tr[i] - qi[i];
    vr[i] = ur; vi[i] = ui; qr[i] = tr[i]; qi[i] = ti[i];
  }
  double d = cr * cr + ci * ci;
  for (int k = 0; k < r->nw; ++k) {
    double sr = b2[2 * nq + k], si = b3[2 * nq + k];
    for (int j = 0; j < nq; ++j) {
      double pq = JP(r, k, j), pv = JP(r, k, nq + j);
      sr += pq * qr[j] + pv * vr[j]; si += pq * qi[j] + pv * vi[j];
    }
    b2[2 * nq + k] = (sr * cr + si * ci) / d;
    b3[2 * nq + k] = (si * cr - sr * ci) / d;
  }
}

/* ---------------------------------------------------------------- one step */

typedef struct {
  double t, tend, tstage_end, h, hold, faccon, theta, hacc, erracc;
  int first, reject, last, caljac, newt;
} State;

enum { NEWTON_OK, NEWTON_SLOW, NEWTON_FAIL };

/* r->scal holds 1 / (atol + rtol |y|): a multiplication where RADAU5 divides */
static double wnorm(const Rad* r, const double* v, int blocks) {
  const int n = r->n;
  const double* isc = r->scal;
  double s = 0.0;
  for (int b = 0; b < blocks; ++b)
    for (int i = 0; i < n; ++i) { double e = v[b * n + i] * isc[i]; s += e * e; }
  return sqrt(s / (blocks * n));
}

/* The stage at the segment's end sees the profile's left limit: a break point is where the next segment
 * starts, and if_else profiles switch branch exactly there. */
static double stage_time(const State* s, double c) {
  double t = s->t + c * s->h;
  return t >= s->tend ? s->tstage_end : t;
}

/* stage values z (relative to y) from the previous step's collocation polynomial; on a first step, Euler's
 * c h f(y) rather than RADAU5's zero: a segment start is not at rest (paper-swing n = 10, eta = 1e-4 s:
 * from zero, 14 Newton failures at segment starts and 1806 steps; from Euler, none and 1783) */
static void start_values(Rad* r, const State* s) {
  int n = r->n;
  double *z = r->z, *f = r->f, *k1 = r->cont + n, *k2 = r->cont + 2 * n, *k3 = r->cont + 3 * n;
  double c[3] = {r->c1, r->c2, 1.0}, c1m1 = r->c1 - 1.0, c2m1 = r->c2 - 1.0;
  double q = s->h / s->hold;
  for (int b = 0; b < 3; ++b) {
    double cq = c[b] * q;
    for (int i = 0; i < n; ++i)
      z[b * n + i] = s->first ? c[b] * s->h * r->fx[i] : cq * (k1[i] + (cq - c2m1) * (k2[i] + (cq - c1m1) * k3[i]));
  }
  double TI[9];
  memcpy(TI, r->TI, sizeof(TI));
  for (int i = 0; i < n; ++i) {
    double z0 = z[i], z1 = z[n + i], z2 = z[2 * n + i];
    f[i] = TI[0] * z0 + TI[1] * z1 + TI[2] * z2;
    f[n + i] = TI[3] * z0 + TI[4] * z1 + TI[5] * z2;
    f[2 * n + i] = TI[6] * z0 + TI[7] * z1 + TI[8] * z2;
  }
}

/* F(z) at the stages, transformed by TI, minus the collocation terms: the right-hand sides in dz */
static int newton_residual(Rad* r, const State* s, const double* y) {
  int n = r->n;
  double c[3] = {r->c1, r->c2, 1.0}, *d = r->dz, *f = r->f, h = s->h;
  for (int b = 0; b < 3; ++b) {
    for (int i = 0; i < n; ++i) r->ya[i] = y[i] + r->z[b * n + i];
    if (rhs(r, stage_time(s, c[b]), r->ya, d + b * n)) return 1;
  }
  memcpy(r->f3, d + 2 * n, (size_t)n * sizeof(double));
  memcpy(r->z3, r->z + 2 * n, (size_t)n * sizeof(double));
  const double g1 = r->u1 / h, ga = r->alph / h, gb = r->beta / h;
  double TI[9];
  memcpy(TI, r->TI, sizeof(TI));
  for (int i = 0; i < n; ++i) {
    double d0 = d[i], d1 = d[n + i], d2 = d[2 * n + i];
    d[i] = TI[0] * d0 + TI[1] * d1 + TI[2] * d2 - g1 * f[i];
    d[n + i] = TI[3] * d0 + TI[4] * d1 + TI[5] * d2 - (ga * f[n + i] - gb * f[2 * n + i]);
    d[2 * n + i] = TI[6] * d0 + TI[7] * d1 + TI[8] * d2 - (gb * f[n + i] + ga * f[2 * n + i]);
  }
  return 0;
}

/* simplified Newton on the transformed stages; NEWTON_SLOW sets *hfac, the step to retry with */
static int newton(Rad* r, State* s, const double* y, double* hfac) {
  int n = r->n, nit = r->nit;
  double dynold = 1.0, thqold = 1.0;
  s->faccon = pow(fmax(s->faccon, 1e-16), 0.8);
  s->theta = fabs(r->thet);
  for (s->newt = 0;;) {
    if (s->newt >= nit || newton_residual(r, s, y)) return NEWTON_FAIL;
    solve_real(r, s->h, r->dz);
    solve_cplx(r, s->h, r->dz + n, r->dz + 2 * n);
    r->st[ST_SOLVES] += 2; r->st[ST_NEWTON]++; s->newt++;
    double dyno = wnorm(r, r->dz, 3);
    if (s->newt > 1 && s->newt < nit) {
      double thq = dyno / dynold;
      s->theta = s->newt == 2 ? thq : sqrt(thq * thqold);
      thqold = thq;
      if (s->theta >= 0.99) return NEWTON_FAIL;
      s->faccon = s->theta / (1.0 - s->theta);
      double dyth = s->faccon * dyno * pow(s->theta, nit - 1 - s->newt) / r->fnewt;
      if (dyth >= 1.0) {  /* would not converge within nit iterations */
        double qn = fmax(1e-4, fmin(20.0, dyth));
        *hfac = 0.8 * pow(qn, -1.0 / (4.0 + nit - 1 - s->newt));
        return NEWTON_SLOW;
      }
    }
    dynold = fmax(dyno, 1e-16);
    double *f = r->f, *z = r->z, T[9];
    const double* dz = r->dz;
    memcpy(T, r->T, sizeof(T));
    for (int i = 0; i < 3 * n; ++i) f[i] += dz[i];
    for (int i = 0; i < n; ++i) {
      double f0 = f[i], f1 = f[n + i], f2 = f[2 * n + i];
      z[i] = T[0] * f0 + T[1] * f1 + T[2] * f2;
      z[n + i] = T[3] * f0 + T[4] * f1 + T[5] * f2;
      z[2 * n + i] = T[6] * f0 + T[7] * f1 + T[8] * f2;
    }
    if (s->faccon * dyno <= r->fnewt) return NEWTON_OK;
  }
}

/* RADAU5's embedded error estimate, with one more solve (from a fresh f) after a rejection: the plain
 * estimate is unbounded for stiff components, (u1/h I - J)^-1 damps them */
static int error_estimate(Rad* r, const State* s, const double* y, double* err) {
  int n = r->n;
  double *e = r->ya, *g = r->yb, *z = r->z;
  const double d0 = r->dd[0] / s->h, d1 = r->dd[1] / s->h, d2 = r->dd[2] / s->h;
  for (int i = 0; i < n; ++i) {
    g[i] = d0 * z[i] + d1 * z[n + i] + d2 * z[2 * n + i];
    e[i] = g[i] + r->fx[i];
  }
  solve_real(r, s->h, e);
  r->st[ST_SOLVES]++;
  *err = fmax(wnorm(r, e, 1), 1e-10);
  if (*err < 1.0 || !(s->first || s->reject)) return 0;
  for (int i = 0; i < n; ++i) e[i] += y[i];
  if (rhs(r, s->t, e, r->yc)) return 1;
  for (int i = 0; i < n; ++i) e[i] = r->yc[i] + g[i];
  solve_real(r, s->h, e);
  r->st[ST_SOLVES]++;
  *err = fmax(wnorm(r, e, 1), 1e-10);
  return 0;
}

/* y += z3 and the collocation polynomial's divided differences (RADAU5's CONT), about the new t */
static void accept_state(Rad* r, double* y) {
  int n = r->n;
  double c1 = r->c1, c2 = r->c2, *z1 = r->z, *z2 = r->z + n, *z3 = r->z + 2 * n, *k = r->cont;
  for (int i = 0; i < n; ++i) {
    double ak = (z1[i] - z2[i]) / (c1 - c2), a3 = (ak - z1[i] / c1) / c2;
    y[i] += z3[i];
    k[i] = y[i];
    k[n + i] = (z2[i] - z3[i]) / (c2 - 1.0);
    k[2 * n + i] = (ak - k[n + i]) / (c1 - 1.0);
    k[3 * n + i] = k[2 * n + i] - a3;
  }
}

static void interpolate(const Rad* r, double sfrac, double* out) {
  int n = r->n;
  const double* k = r->cont;
  double c1m1 = r->c1 - 1.0, c2m1 = r->c2 - 1.0;
  for (int i = 0; i < n; ++i)
    out[i] = k[i] + sfrac * (k[n + i] + (sfrac - c2m1) * (k[2 * n + i] + (sfrac - c1m1) * k[3 * n + i]));
}

/* f(t + h, y + z3) for the next step's error estimate, from the last Newton iteration's stage 3 instead of a
 * new evaluation (RADAU5's): f(y + z3') + J (z3 - z3'), z3' where f was evaluated, J's structure as in the
 * solves. Newton stopped with z3 - z3' below its tolerance, so the estimate moves by far less than its own
 * accuracy; one right-hand side of about 4.7 per step saved: condensed paper-swing 18 % fewer right-hand sides,
 * 8 % less time, the same steps to 0.3 % and the pose to 4e-8. */
static void end_slope(Rad* r) {
  int nq = r->nq, n = r->n;
  double *dq = r->tmp, *dv = r->tmp + nq, *z3 = r->z + 2 * n;
  for (int j = 0; j < 2 * nq; ++j) r->tmp[j] = z3[j] - r->z3[j];
  for (int i = 0; i < nq; ++i) r->fx[i] = r->f3[i] + dv[i];
  for (int i = 0; i < nq; ++i) {
    double s = r->f3[nq + i];
    for (int j = 0; j < nq; ++j) s += JA(r, i, j) * dq[j] + JB(r, i, j) * dv[j];
    r->fx[nq + i] = s;
  }
  for (int k = 0; k < r->nw; ++k) {
    double s = r->f3[2 * nq + k];
    for (int j = 0; j < nq; ++j) s += JP(r, k, j) * dq[j] + JP(r, k, nq + j) * dv[j];
    r->fx[2 * nq + k] = s;
  }
}

/* ---------------------------------------------------------------- set-up */

static void* take(char** pool, size_t bytes) {
  void* out = *pool;
  *pool += (bytes + 15) & ~(size_t)15;
  return out;
}

static size_t max3(const cs_int* v) { cs_int m = v[0] > v[1] ? v[0] : v[1]; return (size_t)(m > v[2] ? m : v[2]); }

/* one block for everything: sizes from CasADi's work queries */
static char* setup(Rad* r, int nq, int nw, const double* p, const double* opt) {
  cs_int a[3], s[3], i[3], w[3];
  radau_act_work(a, s, i, w);
  radau_ode_work(a + 1, s + 1, i + 1, w + 1);
  radau_jac_work(a + 2, s + 2, i + 2, w + 2);
  const cs_int* sp = radau_act_sparsity_out(0);  /* dense m x 1 (radau.py densifies) */
  int n = 2 * nq + nw, m = (int)(sp[0] * sp[1]);
  size_t na = max3(a), ns = max3(s), ni = max3(i), nwk = max3(w);
  size_t dbl = (size_t)n * n + (size_t)nq * nq + 22 * (size_t)n + nq + nwk + 3 * (size_t)m;
  size_t bytes = 16 * (32 + na + ns + ni) + 8 * dbl + 16 * ((size_t)nq * nq + nq + n) + 2 * 4 * nq + 4096;
  char* block = calloc(1, bytes);
  if (!block) return 0;
  char* pool = block;
  memset(r, 0, sizeof(*r));
  r->m = m;
  r->l = take(&pool, 8 * (size_t)m); r->v = take(&pool, 8 * (size_t)m); r->a = take(&pool, 8 * (size_t)m);
  r->nq = nq; r->nw = nw; r->n = n; r->p = p;
  r->arg = take(&pool, 8 * na); r->res = take(&pool, 8 * ns); r->iw = take(&pool, 8 * ni);
  r->w = take(&pool, 8 * nwk);
  r->J = take(&pool, 8 * (size_t)n * n); r->M1 = take(&pool, 8 * (size_t)nq * nq);
  r->M2 = take(&pool, 16 * (size_t)nq * nq); r->cr = take(&pool, 16 * (size_t)nq);
  r->piv1 = take(&pool, 4 * nq); r->piv2 = take(&pool, 4 * nq);
  double** bufs[] = {&r->scal, &r->fx, &r->tmp, &r->ya, &r->yb, &r->yc, &r->f3, &r->z3};
  for (int k = 0; k < 8; ++k) *bufs[k] = take(&pool, 8 * (size_t)n);
  r->z = take(&pool, 24 * (size_t)n); r->f = take(&pool, 24 * (size_t)n); r->dz = take(&pool, 24 * (size_t)n);
  r->cont = take(&pool, 32 * (size_t)n);
  const double* c = opt + O_COEF;  /* T, TI, u1, alph, beta, c1, c2, dd */
  memcpy(r->T, c, 9 * sizeof(double)); memcpy(r->TI, c + 9, 9 * sizeof(double));
  r->u1 = c[18]; r->alph = c[19]; r->beta = c[20]; r->c1 = c[21]; r->c2 = c[22];
  memcpy(r->dd, c + 23, 3 * sizeof(double));
  r->rtol = opt[O_RTOL]; r->atol = opt[O_ATOL]; r->thet = opt[O_THET]; r->nit = (int)opt[O_NIT];
  r->fnewt = fmax(10 * 1e-16 / r->rtol, fmin(0.03, sqrt(r->rtol)));
  return block;
}

/* ---------------------------------------------------------------- the driver */

enum { NEED_NONE, NEED_LU, NEED_JAC };

/* Hairer & Wanner's controller: err^(1/4) with a safety factor that drops with the Newton iterations
 * spent, and Gustafsson's predictive correction after the second accepted step */
static double new_step(State* s, double err, int nit, int accepted) {
  const double safe = 0.9, facl = 5.0, facr = 0.125;
  double fac = fmin(safe, safe * (1 + 2 * nit) / (s->newt + 2 * nit));
  double quot = fmax(facr, fmin(facl, pow(err, 0.25) / fac));
  if (accepted) {
    if (s->hacc > 0.0) {
      double gus = s->hacc / s->h * pow(err * err / s->erracc, 0.25) / safe;
      quot = fmax(quot, fmax(facr, fmin(facl, gus)));
    }
    s->hacc = s->h;
    s->erracc = fmax(1e-2, err);
  }
  return s->h / quot;
}

/* after an accepted step at s->t: the next h, and whether J and the LU factors can be kept */
static int next_after_accept(Rad* r, State* s, double hnew, double hmax) {
  const double quot1 = 1.0, quot2 = 1.2;
  hnew = fmin(fabs(hnew), hmax);
  if (s->reject) hnew = fmin(hnew, s->h);
  s->reject = 0;
  if (s->t + hnew / quot1 >= s->tend) {
    s->h = s->tend - s->t;
    s->last = 1;
  } else {
    double qt = hnew / s->h;
    if (s->theta <= r->thet && qt >= quot1 && qt <= quot2) return NEED_NONE;
    s->h = hnew;
  }
  return s->theta <= r->thet ? NEED_LU : NEED_JAC;
}

static void output_until(Rad* r, const State* s, const double* tout, int nout, int* k, double* yout) {
  for (; *k < nout && tout[*k] <= s->t; ++*k) interpolate(r, (tout[*k] - s->t) / s->hold, yout + (size_t)*k * r->n);
}

/* the next step's h when this one is rejected (error test or Newton); J is kept if it is from this step */
static int retry(State* s, double h) {
  s->h = h; s->reject = 1; s->last = 0;
  return s->caljac ? NEED_LU : NEED_JAC;
}

/* Integrate y from t0 through the output times tout[0 .. nout-1] (increasing, tout[nout-1] the end), starting
 * afresh (no history). yout: nout rows of n = 2 nq + nw. info: [t reached, h proposed next, h last].
 * Returns RAD_OK or the failure code; st[]: the statistics (ST_*). */
int radau5_solve(const double* p, int nq, int nw, double t0, int nout, const double* tout, double* y,
                 double* yout, const double* opt, long long* st, double* info) {
  Rad r;
  char* block = nout > 0 ? setup(&r, nq, nw, p, opt) : 0;
  if (!block) return RAD_INPUT;
  State s = {0};
  s.t = t0; s.tend = tout[nout - 1]; s.tstage_end = nextafter(s.tend, -INFINITY);
  s.first = 1; s.faccon = 1.0; s.theta = r.thet; s.hold = 1.0;
  double hmax = opt[O_HMAX] > 0 ? opt[O_HMAX] : s.tend - t0, hnew = 0.0, hfac = 1.0, err = 0.0;
  long long max_steps = (long long)opt[O_MAX_STEPS], since_out = 0;
  int k = 0, nsing = 0, rc = RAD_OK, need = NEED_JAC;
  s.h = fmin(opt[O_H0] > 0 ? opt[O_H0] : 1e-6, hmax);
  if (s.t + 1.0001 * s.h >= s.tend) { s.h = s.tend - s.t; s.last = 1; }
  if (rhs(&r, s.t, y, r.fx)) { rc = RAD_EVAL; goto done; }
  for (;;) {
    if (need == NEED_JAC) {
      if (jac(&r, s.t, y)) { rc = RAD_EVAL; goto done; }
      s.caljac = 1;
    }
    if (need != NEED_NONE && decompose(&r, s.h)) {
      if (++nsing >= 5) { rc = RAD_SINGULAR; goto done; }
      need = retry(&s, 0.5 * s.h);
      continue;
    }
    if (++since_out > max_steps) { rc = RAD_MAX_STEPS; goto done; }
    if (0.1 * fabs(s.h) <= fabs(s.t) * 1e-16 || s.h <= 0.0) { rc = RAD_SMALL_STEP; goto done; }
    r.st[ST_STEPS]++;
    for (int i = 0; i < r.n; ++i) r.scal[i] = 1.0 / (r.atol + r.rtol * fabs(y[i]));
    start_values(&r, &s);
    int conv = newton(&r, &s, y, &hfac);
    if (conv != NEWTON_OK) {
      r.st[ST_NEWTON_FAIL]++;
      need = retry(&s, s.h * (conv == NEWTON_SLOW ? hfac : 0.5));
      continue;
    }
    if (error_estimate(&r, &s, y, &err)) { rc = RAD_EVAL; goto done; }
    hnew = new_step(&s, err, r.nit, err < 1.0);
    if (err >= 1.0) {
      r.st[ST_REJECTED]++;
      need = retry(&s, s.first ? 0.1 * s.h : hnew);
      continue;
    }
    s.first = 0; s.caljac = 0; r.st[ST_ACCEPTED]++;
    s.hold = s.h;
    s.t = s.last ? s.tend : s.t + s.h;
    accept_state(&r, y);
    int before = k;
    output_until(&r, &s, tout, nout, &k, yout);
    if (k > before) since_out = 0;
    if (s.last) break;
    end_slope(&r);
    need = next_after_accept(&r, &s, hnew, hmax);
  }
  hnew = fmin(fabs(hnew), hmax);
done:
  info[0] = s.t; info[1] = hnew > 0 ? hnew : s.h; info[2] = s.h;
  memcpy(st, r.st, sizeof(r.st));
  free(block);
  return rc;
}

/* (c I - J) and ((alph + i beta) / h I - J) at full size n, factorised: what the condensation saves */
static int decompose_full(Rad* r, double h, double* a, double* ar, double* ai, int* piv) {
  int n = r->n;
  double c = r->u1 / h, cr = r->alph / h, ci = r->beta / h;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      double d = (i == j), Jij = r->J[i + (size_t)j * n];
      a[i * n + j] = c * d - Jij; ar[i * n + j] = cr * d - Jij; ai[i * n + j] = ci * d;
    }
  return lu_real(a, n, piv) || lu_cplx(ar, ai, n, piv);
}

/* the cost of one evaluation, for the benchmark: seconds per call over reps; what = 0: the condensed
 * factorisation pair (real and complex, size nq), 1: the right-hand side, 2: the Jacobian, 3: a real and a
 * complex condensed solve, 4: the factorisation pair at full size n */
#include <time.h>
double radau5_time(int what, const double* p, int nq, int nw, double t, const double* y, const double* opt, int reps) {
  Rad r;
  char* block = setup(&r, nq, nw, p, opt);
  size_t nn = (size_t)r.n * r.n;
  double* full = what == 4 ? malloc(3 * nn * sizeof(double) + r.n * sizeof(int)) : 0;
  if (!block || jac(&r, t, y) || (what == 4 && !full)) { free(block); free(full); return -1.0; }
  struct timespec a, b;
  clock_gettime(CLOCK_MONOTONIC, &a);
  for (int k = 0; k < reps; ++k) {
    double h = 1e-3 * (1 + 1e-3 * k);
    if (what == 0) decompose(&r, h);
    else if (what == 1) rhs(&r, t, y, r.fx);
    else if (what == 2) jac(&r, t, y);
    else if (what == 4) decompose_full(&r, h, full, full + nn, full + 2 * nn, (int*)(full + 3 * nn));
    else {
      if (k == 0) decompose(&r, 1e-3);
      for (int i = 0; i < 3 * r.n; ++i) r.dz[i] = 1e-3 * (i % 7);
      solve_real(&r, 1e-3, r.dz);
      solve_cplx(&r, 1e-3, r.dz + r.n, r.dz + 2 * r.n);
    }
  }
  clock_gettime(CLOCK_MONOTONIC, &b);
  free(block); free(full);
  return ((b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec)) / reps;
}

/* the stage systems at (t, y) and step h, solved by the condensed path: b[0 .. n) by (u1 / h I - J),
 * b[n .. 2n) + i b[2n .. 3n) by ((alph + i beta) / h I - J), in place (for the tests) */
int radau5_stage_solve(const double* p, int nq, int nw, double t, const double* y, const double* opt, double h,
                       double* b) {
  Rad r;
  char* block = setup(&r, nq, nw, p, opt);
  int rc = !block || jac(&r, t, y) || decompose(&r, h);
  if (!rc) {
    solve_real(&r, h, b);
    solve_cplx(&r, h, b + r.n, b + 2 * r.n);
  }
  free(block);
  return rc;
}
