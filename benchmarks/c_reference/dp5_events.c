/* A plain C reference of walkerlab's integrator: Dormand–Prince 5(4) with events and resets.
 *
 * The same algorithm as walkerlab.hybrid.engine.loop.integrate_core, restricted to what the
 * benchmarks use (method dp5, no sensitivities, no t_eval, no step record, no blanking, no
 * initial arming: events arm by the event_tol rule):
 *
 *  - the tableau (A with the first-same-as-last row, error weights E, dense-output matrix P)
 *    is passed in from walkerlab's own tableau, so both run exactly the same coefficients;
 *  - step-size control: RMS error norm with scale atol + max(|y0|, |y1|) rtol, safety 0.9,
 *    factors in [0.2, 10], no growth right after a rejection; Hairer's initial step;
 *  - dense output y(θ) = y0 + Σ_j Q_j θ^(j+1) with Q = h Kᵀ P (Shampine's quartic);
 *  - events: on every accepted step each event function is sampled at `samples`
 *    sub-intervals on the dense output (with central-difference time derivatives where an
 *    interior extremum may hide two roots), a sign change in the event's direction brackets a
 *    root refined by the Illinois method to time_tol; the earliest root and every root within
 *    simultaneous_tol of it are applied at that instant, in ascending event index;
 *  - arming, bounce (Zeno) detection and closest approach as in walkerlab.
 *
 * Option and counter layouts are walkerlab.hybrid.engine.layout's F_*, I_* and N_* constants.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "wl_model.h"

enum { F_RTOL, F_ATOL, F_H0, F_HMAX, F_EVENT_TOL, F_TIME_TOL, F_SIMUL_TOL, F_ZENO_DT, F_T0,
       F_TEND };
enum { I_MAX_STEPS, I_MAX_EVENTS, I_ZENO_COUNT, I_SAMPLES, I_KSTATE, I_SAVE_STEPS,
       I_EXTREMA };
/* counters: walkerlab's six, then the number of event-function evaluations */
enum { N_STEPS, N_ACCEPTED, N_REJECTED, N_RHS, N_EVENTS, N_ERR_EVENT, N_EVENT_EVALS };
enum { STATUS_END = 0, STATUS_TERMINAL = 1, STATUS_MAX_STEPS = -1, STATUS_STEP_TOO_SMALL = -2,
       STATUS_ZENO = -3, STATUS_MAX_EVENTS = -4, STATUS_NONFINITE = -5, STATUS_BAD_INPUT = -6 };

#define SAFETY 0.9
#define MIN_FACTOR 0.2
#define MAX_FACTOR 10.0
#define FD_REL 6.0554544523933395e-06
#define NCOEF 4

/* Python's min and max (walkerlab's numba code uses them): plain comparisons, where libm's
 * fmin/fmax would be function calls under -O2 (their NaN rules forbid inlining) */
static inline double dmin(double a, double b)
{
    return b < a ? b : a;
}

static inline double dmax(double a, double b)
{
    return b > a ? b : a;
}

/* everything the event helpers need about the current step */
typedef struct {
    const wl_model *md;
    const double *Dc;     /* NCOEF x n dense-output coefficients */
    const double *Y0;     /* state at the start of the step */
    const int64_t *s;
    const double *p;
    double *xw;           /* n: work state */
    double *hw;           /* m: work event values */
    int64_t *n_evals;
} step_ctx;

static void dense_eval(const double *Dc, const double *Y0, double theta, int n, double *out)
{
    for (int c = 0; c < n; c++) {
        double acc = 0.0, pw = theta;
        for (int j = 0; j < NCOEF; j++) {
            acc += Dc[j * n + c] * pw;
            pw *= theta;
        }
        out[c] = Y0[c] + acc;
    }
}

static double event_at(const step_ctx *cx, double theta, int i)
{
    dense_eval(cx->Dc, cx->Y0, theta, cx->md->n, cx->xw);
    cx->md->events(cx->xw, cx->s, cx->p, cx->hw);
    ++*cx->n_evals;
    return cx->hw[i];
}

/* Illinois iteration on θ in [ta, tb] with d*ha < 0 <= d*hb; returns the post-side θ. */
static double refine_root(const step_ctx *cx, int i, int d, double ta, double ha, double tb,
                          double hb, double tol)
{
    int side = 0;
    for (int it = 0; it < 200; it++) {
        if (tb - ta <= tol)
            break;
        double tm = (ta * hb - tb * ha) / (hb - ha);
        if (!(tm > ta && tm < tb))
            tm = 0.5 * (ta + tb);
        double hm = event_at(cx, tm, i);
        int post = d != 0 ? d * hm >= 0.0 : hm * ha <= 0.0;
        if (post) {
            tb = tm;
            hb = hm;
            if (side == -1)
                ha *= 0.5;
            side = -1;
        } else {
            ta = tm;
            ha = hm;
            if (side == 1)
                hb *= 0.5;
            side = 1;
        }
    }
    return tb;
}

/* Golden-section search for the extremum of sgn*h_i on [ta, tb]; stops once sgn*h >= target.
 * Returns θ and stores h there in *hbest. */
static double extremum(const step_ctx *cx, int i, int sgn, double ta, double tb, double tol,
                       double target, double *hbest)
{
    const double gr = 0.6180339887498949;
    double a = ta, b = tb;
    double c = b - gr * (b - a), e = a + gr * (b - a);
    double hc = event_at(cx, c, i), he = event_at(cx, e, i);
    for (int it = 0; it < 100; it++) {
        if (sgn * hc >= target) {
            *hbest = hc;
            return c;
        }
        if (sgn * he >= target) {
            *hbest = he;
            return e;
        }
        if (b - a <= tol)
            break;
        if (sgn * hc > sgn * he) {
            b = e;
            e = c;
            he = hc;
            c = b - gr * (b - a);
            hc = event_at(cx, c, i);
        } else {
            a = c;
            c = e;
            hc = he;
            e = a + gr * (b - a);
            he = event_at(cx, e, i);
        }
    }
    if (sgn * hc > sgn * he) {
        *hbest = hc;
        return c;
    }
    *hbest = he;
    return e;
}

/* Apply reset i to (x, s) in place; returns the normalised transversality h_x·f⁻/(|h_x||f⁻|).
 * w: 6n doubles of work space, sw: nsd int64. */
static double apply_event(const wl_model *md, int i, double *x, int64_t *s, const double *p,
                          double *w, int64_t *sw, double *hw1, double *hw2, int64_t *n_evals)
{
    int n = md->n;
    double *xc = w, *xplus = w + n, *fm = w + 2 * n, *fpl = w + 3 * n, *hx = w + 4 * n;
    double *xw = w + 5 * n;
    memcpy(xc, x, n * sizeof(double));
    md->rhs(xc, s, p, fm);
    md->reset(i, xc, s, p, xplus, sw);
    md->rhs(xplus, sw, p, fpl);
    if (md->event_grad) {
        md->event_grad(i, xc, s, p, hx);
    } else {
        memcpy(xw, xc, n * sizeof(double));
        for (int j = 0; j < n; j++) {
            double v = xc[j], hh = (v + FD_REL * dmax(fabs(v), 1.0)) - v;
            xw[j] = v + hh;
            md->events(xw, s, p, hw1);
            xw[j] = v - hh;
            md->events(xw, s, p, hw2);
            xw[j] = v;
            hx[j] = (hw1[i] - hw2[i]) / (2.0 * hh);
        }
        *n_evals += 2 * n;
    }
    double denom = 0.0, nh = 0.0, nf = 0.0;
    for (int j = 0; j < n; j++) {
        denom += hx[j] * fm[j];
        nh += hx[j] * hx[j];
        nf += fm[j] * fm[j];
    }
    memcpy(x, xplus, n * sizeof(double));
    memcpy(s, sw, md->nsd * sizeof(int64_t));
    return nh > 0.0 && nf > 0.0 ? denom / sqrt(nh * nf) : 0.0;
}

static int armed_by_rule(int d, double v, double etol)
{
    return d == 0 ? fabs(v) > etol : d * v < -etol;
}

/* Integrate the linked model from (x, s) at fopts[F_T0] to fopts[F_TEND] (see the top).
 *
 * tabA: (n_stages+1)^2 row-major, row n_stages holding B; tabE: n_stages+1 error weights;
 * tabP: (n_stages+1) x 4 dense-output matrix. x (n) and s (nsd) are updated in place.
 * Outputs: *t_out, info[7], the event log ev_t, ev_i, ev_x (state after each reset, n per
 * event) and ev_tr (transversality) with room for iopts[I_MAX_EVENTS] events; the closest
 * approach of each event, clear_v, clear_t (m) and clear_x (m x n). Returns the status. */
int wl_integrate(const double *tabA, const double *tabE, const double *tabP, int n_stages,
                 int error_order, double *x, int64_t *s, const double *p,
                 const double *fopts, const int64_t *iopts, const int64_t *directions,
                 const int64_t *terminal, double *t_out, int64_t *info, double *ev_t,
                 int64_t *ev_i, double *ev_x, double *ev_tr, double *clear_v, double *clear_t,
                 double *clear_x)
{
    const wl_model *md = &wl_the_model;
    const int n = md->n, m = md->m, nsd = md->nsd;
    const int ntot = n_stages + 1;
    const double err_exp = -1.0 / (error_order + 1.0);
    const double rtol = fopts[F_RTOL], atol = fopts[F_ATOL], hmax = fopts[F_HMAX];
    const double etol = fopts[F_EVENT_TOL], ttol = fopts[F_TIME_TOL];
    const double simul = fopts[F_SIMUL_TOL], zeno_dt = fopts[F_ZENO_DT];
    const double t0 = fopts[F_T0], t_end = fopts[F_TEND];
    const int64_t max_steps = iopts[I_MAX_STEPS], max_events = iopts[I_MAX_EVENTS];
    const int64_t zeno_count = iopts[I_ZENO_COUNT];
    const int ns = (int)iopts[I_SAMPLES];
    const int extrema = iopts[I_EXTREMA] != 0;
    if (iopts[I_KSTATE] != 0 || iopts[I_SAVE_STEPS] != 0 || ns < 1)
        return STATUS_BAD_INPUT;

    /* work space: one block of doubles, one of ints */
    size_t nd = (size_t)ntot * n + 3 * n + NCOEF * n + 3 * n + 6 * n
                + 2 * (size_t)(ns + 1) * m + 5 * m;
    double *mem = malloc(nd * sizeof(double));
    int *flags = malloc((6 * (size_t)m + 1) * sizeof(int));
    int64_t *sw = malloc(((size_t)nsd + 1) * sizeof(int64_t));
    if (!mem || !flags || !sw) {
        free(mem);
        free(flags);
        free(sw);
        return STATUS_BAD_INPUT;
    }
    double *K = mem, *Y = K + ntot * n, *Ynew = Y + n, *Ytmp = Ynew + n, *Dc = Ytmp + n;
    double *xs = Dc + NCOEF * n, *xb = xs + n, *fb = xb + n, *aw = fb + n;
    double *hs = aw + 6 * n, *hd = hs + (ns + 1) * m, *hw = hd + (ns + 1) * m;
    double *hcur = hw + m, *hbefore = hcur + m, *cand_theta = hbefore + m, *hfd = cand_theta + m;
    int *armed = flags, *armed_scan = armed + m, *cand_flag = armed_scan + m;
    int *applied = cand_flag + m, *leaving = applied + m, *occ = leaving + m;
    int64_t n_evals = 0;
    step_ctx cx = {md, Dc, Y, s, p, xs, hw, &n_evals};

    memcpy(Y, x, n * sizeof(double));
    for (int k = 0; k < N_EVENT_EVALS + 1; k++)
        info[k] = 0;
    info[N_ERR_EVENT] = -1;
    for (int i = 0; i < m; i++) {
        leaving[i] = 0;
        occ[i] = 0;
        clear_v[i] = INFINITY;
        clear_t[i] = NAN;
        for (int c = 0; c < n; c++)
            clear_x[i * n + c] = NAN;
    }
    int zeno_event = -1;
    int64_t ne = 0;
    double t = t0;
    md->rhs(Y, s, p, K);
    info[N_RHS] += 1;
    if (m > 0) {
        md->events(Y, s, p, hcur);
        n_evals++;
        for (int i = 0; i < m; i++)
            armed[i] = armed_by_rule((int)directions[i], hcur[i], etol);
    }

    /* initial step (Hairer, Norsett & Wanner II.4) */
    double h = fopts[F_H0];
    if (!(h > 0.0)) {
        double d0 = 0.0, d1 = 0.0, d2 = 0.0;
        for (int c = 0; c < n; c++) {
            double sc = atol + fabs(Y[c]) * rtol;
            d0 += (Y[c] / sc) * (Y[c] / sc);
            d1 += (K[c] / sc) * (K[c] / sc);
        }
        d0 = sqrt(d0 / n);
        d1 = sqrt(d1 / n);
        double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
        h0 = dmin(h0, t_end - t0);
        for (int c = 0; c < n; c++)
            Ytmp[c] = Y[c] + h0 * K[c];
        md->rhs(Ytmp, s, p, K + n);
        info[N_RHS] += 1;
        for (int c = 0; c < n; c++) {
            double v = (K[n + c] - K[c]) / (atol + fabs(Y[c]) * rtol);
            d2 += v * v;
        }
        d2 = sqrt(d2 / n) / h0;
        double h1 = (d1 <= 1e-15 && d2 <= 1e-15)
                        ? dmax(1e-6, h0 * 1e-3)
                        : pow(0.01 / dmax(d1, d2), 1.0 / (error_order + 1.0));
        h = dmin(100.0 * h0, h1);
    }
    h = dmin(h, hmax);

    int status = STATUS_END, need_f0 = 0;
    double last_event_t = -INFINITY;
    int64_t consec = 0;
    for (;;) {
        if (t >= t_end) {
            status = STATUS_END;
            break;
        }
        if (info[N_STEPS] >= max_steps) {
            status = STATUS_MAX_STEPS;
            break;
        }
        double hmin = 10.0 * (nextafter(t, INFINITY) - t);
        if (t_end - t <= hmin) {
            t = t_end;
            status = STATUS_END;
            break;
        }
        h = dmin(h, hmax);
        int reaches_end = 0, rejected = 0;
        double h_next = h;
        /* ---- one accepted step ---- */
        for (;;) {
            if (h < hmin) {
                status = STATUS_STEP_TOO_SMALL;
                break;
            }
            if (t + h >= t_end) {
                h = t_end - t;
                reaches_end = 1;
            } else {
                reaches_end = 0;
            }
            int j0 = need_f0 ? 0 : 1;
            for (int j = j0; j < ntot; j++) {
                for (int c = 0; c < n; c++) {
                    double acc = 0.0;
                    for (int r = 0; r < j; r++)
                        acc += tabA[j * ntot + r] * K[r * n + c];
                    Ytmp[c] = Y[c] + h * acc;
                }
                md->rhs(Ytmp, s, p, K + j * n);
                if (j == n_stages)
                    memcpy(Ynew, Ytmp, n * sizeof(double));
            }
            info[N_RHS] += ntot - j0;
            need_f0 = 0;
            info[N_STEPS] += 1;
            double acc = 0.0;
            for (int c = 0; c < n; c++) {
                double e = 0.0;
                for (int r = 0; r < ntot; r++)
                    e += K[r * n + c] * tabE[r];
                double sc = atol + dmax(fabs(Y[c]), fabs(Ynew[c])) * rtol;
                acc += (h * e / sc) * (h * e / sc);
            }
            double err = sqrt(acc / n);
            if (err < 1.0) {
                double factor = err == 0.0 ? MAX_FACTOR
                                           : dmin(MAX_FACTOR, SAFETY * pow(err, err_exp));
                if (rejected)
                    factor = dmin(1.0, factor);
                h_next = h * factor;
                break;
            }
            if (!isfinite(err))
                h *= MIN_FACTOR;
            else
                h *= dmax(MIN_FACTOR, SAFETY * pow(err, err_exp));
            rejected = 1;
            info[N_REJECTED] += 1;
        }
        if (status == STATUS_STEP_TOO_SMALL)
            break;
        int finite = 1;
        for (int c = 0; c < n; c++)
            finite &= isfinite(Ynew[c]) != 0;
        if (!finite) {
            status = STATUS_NONFINITE;
            break;
        }
        info[N_ACCEPTED] += 1;
        for (int j = 0; j < NCOEF; j++)
            for (int c = 0; c < n; c++) {
                double acc = 0.0;
                for (int r = 0; r < ntot; r++)
                    acc += K[r * n + c] * tabP[r * NCOEF + j];
                Dc[j * n + c] = h * acc;
            }

        /* ---- events in this step ---- */
        int found = 0;
        double theta_g = 1.0;
        if (m > 0) {
            for (int i = 0; i < m; i++) {
                hs[i] = hcur[i];
                armed_scan[i] = armed[i];
                cand_flag[i] = 0;
            }
            for (int j = 1; j <= ns; j++) {
                dense_eval(Dc, Y, (double)j / ns, n, xs);
                md->events(xs, s, p, hs + j * m);
            }
            n_evals += ns;
            /* time derivatives at the samples, only where an event comes near zero compared
             * with how much it varies over the step (or is disarmed) */
            int need_hd = 0;
            if (extrema) {
                for (int i = 0; i < m && !need_hd; i++) {
                    double lo = INFINITY, var = 0.0;
                    for (int j = 0; j <= ns; j++) {
                        double v = hs[j * m + i];
                        if (isnan(v)) {
                            lo = 0.0;
                            break;
                        }
                        lo = dmin(lo, fabs(v));
                        if (j > 0)
                            var = dmax(var, fabs(v - hs[(j - 1) * m + i]));
                        if (j > 1)
                            var = dmax(var, fabs(v - 2.0 * hs[(j - 1) * m + i]
                                                 + hs[(j - 2) * m + i]));
                    }
                    need_hd = lo <= 4.0 * var + etol || !armed[i];
                }
            }
            if (!need_hd) {
                memset(hd, 0, (size_t)(ns + 1) * m * sizeof(double));
            } else {
                const double dth = 1e-5;
                for (int j = 0; j <= ns; j++) {
                    double th = (double)j / ns;
                    dense_eval(Dc, Y, th + dth, n, xs);
                    md->events(xs, s, p, hd + j * m);
                    dense_eval(Dc, Y, th - dth, n, xs);
                    md->events(xs, s, p, hw);
                    for (int i = 0; i < m; i++)
                        hd[j * m + i] = (hd[j * m + i] - hw[i]) / (2.0 * dth);
                }
                n_evals += 2 * (ns + 1);
            }
            double tol_theta = ttol / h;
            /* an armed event already on its post-crossing side fires at the start */
            for (int i = 0; i < m; i++) {
                int d = (int)directions[i];
                double a = hs[i];
                if (armed_scan[i] && !isnan(a) && (d != 0 ? d * a >= 0.0 : a == 0.0)) {
                    cand_theta[i] = 0.0;
                    cand_flag[i] = 1;
                    found = 1;
                }
            }
            for (int j = 0; j < ns && !found; j++) {
                double ta = (double)j / ns, tb = (double)(j + 1) / ns;
                for (int i = 0; i < m; i++) {
                    double a = hs[j * m + i], b = hs[(j + 1) * m + i];
                    double da = hd[j * m + i], db = hd[(j + 1) * m + i];
                    int d = (int)directions[i];
                    double tm, hm;
                    if (need_hd && d != 0 && d * a > 0.0 && d * b > 0.0 && d * da > 0.0
                        && d * db < 0.0) {
                        /* extremum beyond the guard: its depth is a negative clearance */
                        tm = extremum(&cx, i, d, ta, tb, tol_theta, INFINITY, &hm);
                        if (-d * hm < clear_v[i]) {
                            clear_v[i] = -d * hm;
                            clear_t[i] = t + tm * h;
                            dense_eval(Dc, Y, tm, n, clear_x + i * n);
                        }
                    }
                    if (isnan(a) || isnan(b)) {
                        if (isnan(b))
                            armed_scan[i] = 0;
                        continue;
                    }
                    if (!armed_scan[i]) {
                        /* a disarmed event may leave to the side it crosses from and come
                         * back within this sub-interval: beyond event_tol that arms it */
                        if (extrema) {
                            for (int sgn = 1; sgn >= -1; sgn -= 2) {
                                if (d != 0 && sgn != -d)
                                    continue;
                                if (!(sgn * da > 0.0 && sgn * db < 0.0))
                                    continue;
                                tm = extremum(&cx, i, sgn, ta, tb, tol_theta, etol, &hm);
                                if (sgn * hm > etol) {
                                    armed_scan[i] = 1;
                                    if (-sgn * b >= 0.0) {
                                        cand_theta[i] = refine_root(&cx, i, -sgn, tm, hm, tb, b,
                                                                    tol_theta);
                                        cand_flag[i] = 1;
                                    }
                                    break;
                                }
                            }
                            if (cand_flag[i] || armed_scan[i])
                                continue;
                        }
                        if (leaving[i] && d * b > etol)
                            zeno_event = i;      /* came back through the guard unarmed */
                        armed_scan[i] = armed_by_rule(d, b, etol);
                        continue;
                    }
                    int cross = d > 0 ? (a < 0.0 && b >= 0.0)
                              : d < 0 ? (a > 0.0 && b <= 0.0) : (a != 0.0 && a * b <= 0.0);
                    if (cross) {
                        cand_theta[i] = refine_root(&cx, i, d, ta, a, tb, b, tol_theta);
                        cand_flag[i] = 1;
                        continue;
                    }
                    if (!extrema)
                        continue;
                    /* interior extremum on the pre-crossing side */
                    for (int sgn = 1; sgn >= -1; sgn -= 2) {
                        if ((d != 0 && sgn != d) || !(sgn * a < 0.0 && sgn * b < 0.0))
                            continue;
                        if (!(sgn * da > 0.0 && sgn * db < 0.0))
                            continue;
                        tm = extremum(&cx, i, sgn, ta, tb, tol_theta, 0.0, &hm);
                        if (-sgn * hm < clear_v[i]) {
                            clear_v[i] = -sgn * hm;
                            clear_t[i] = t + tm * h;
                            dense_eval(Dc, Y, tm, n, clear_x + i * n);
                        }
                        if (sgn * hm >= 0.0) {
                            cand_theta[i] = refine_root(&cx, i, sgn, ta, a, tm, hm, tol_theta);
                            cand_flag[i] = 1;
                        }
                    }
                }
                for (int i = 0; i < m; i++)
                    found |= cand_flag[i];
            }
            if (found) {
                double th_min = 2.0;
                for (int i = 0; i < m; i++)
                    if (cand_flag[i] && cand_theta[i] < th_min)
                        th_min = cand_theta[i];
                theta_g = th_min;
                for (int i = 0; i < m; i++) {
                    if (!cand_flag[i])
                        continue;
                    if (cand_theta[i] <= th_min + simul / h)
                        theta_g = dmax(theta_g, cand_theta[i]);
                    else
                        cand_flag[i] = 0;
                }
            }
        }
        if (zeno_event >= 0) {
            status = STATUS_ZENO;
            info[N_ERR_EVENT] = zeno_event;
            break;
        }
        if (!found) {
            memcpy(Y, Ynew, n * sizeof(double));
            t = reaches_end ? t_end : t + h;
            memcpy(K, K + n_stages * n, n * sizeof(double));
            for (int i = 0; i < m; i++) {
                hcur[i] = hs[ns * m + i];
                armed[i] = armed_scan[i];
                if (armed[i])
                    leaving[i] = 0;
            }
            h = h_next;
            continue;
        }

        /* ---- apply the events of this instant ---- */
        dense_eval(Dc, Y, theta_g, n, Ytmp);
        memcpy(Y, Ytmp, n * sizeof(double));
        t = t + theta_g * h;
        md->events(Y, s, p, hbefore);
        n_evals++;
        int stop = 0;
        for (int i = 0; i < m; i++)
            applied[i] = 0;
        for (int i = 0; i < m; i++) {
            if (!cand_flag[i])
                continue;
            md->events(Y, s, p, hw);
            n_evals++;
            int d = (int)directions[i];
            if (d != 0 && d * hw[i] < -etol)
                continue;             /* an earlier reset of this instant undid the crossing */
            if (clear_v[i] > 0.0) {   /* it crossed: the clearance is not positive */
                clear_v[i] = -1e-300;
                clear_t[i] = t;
                memcpy(clear_x + i * n, Y, n * sizeof(double));
            }
            ev_t[ne] = t;
            ev_i[ne] = i;
            ev_tr[ne] = apply_event(md, i, Y, s, p, aw, sw, hw, hfd, &n_evals);
            memcpy(ev_x + ne * n, Y, n * sizeof(double));
            ne++;
            applied[i] = 1;
            occ[i] += 1;
            if (terminal[i] > 0 && occ[i] >= terminal[i])
                stop = 1;
        }
        info[N_EVENTS] = ne;
        md->events(Y, s, p, hcur);
        n_evals++;
        for (int i = 0; i < m; i++) {
            double v = hcur[i];
            int d = (int)directions[i];
            if (isnan(v))
                armed[i] = 0;
            else if (applied[i] || isnan(hbefore[i]) || fabs(v - hbefore[i]) > etol)
                armed[i] = armed_by_rule(d, v, etol);
            else
                armed[i] = armed[i] || armed_by_rule(d, v, etol);
        }
        /* guard velocity just after the reset: a bounce must arm again before it crosses */
        memcpy(xb, Y, n * sizeof(double));
        md->rhs(xb, s, p, fb);
        const double dtv = 1e-7;
        for (int c = 0; c < n; c++)
            xs[c] = xb[c] + dtv * fb[c];
        md->events(xs, s, p, hw);
        for (int c = 0; c < n; c++)
            xs[c] = xb[c] - dtv * fb[c];
        md->events(xs, s, p, hbefore);
        n_evals += 2;
        for (int i = 0; i < m; i++)
            if (applied[i] && directions[i] != 0 && !armed[i])
                leaving[i] = directions[i] * (hw[i] - hbefore[i]) < 0.0;
        need_f0 = 1;
        consec = t - last_event_t < zeno_dt ? consec + 1 : 0;
        last_event_t = t;
        if (consec >= zeno_count) {
            status = STATUS_ZENO;
            info[N_ERR_EVENT] = ev_i[ne - 1];
            break;
        }
        if (stop) {
            status = STATUS_TERMINAL;
            break;
        }
        if (ne >= max_events) {
            status = STATUS_MAX_EVENTS;
            break;
        }
        h = h_next;
    }
    memcpy(x, Y, n * sizeof(double));
    *t_out = t;
    info[N_EVENT_EVALS] = n_evals;
    free(mem);
    free(flags);
    free(sw);
    return status;
}

/* The linked model's kernels and sizes, for checks against walkerlab from Python. */
void wl_sizes(int *out)
{
    out[0] = wl_the_model.n;
    out[1] = wl_the_model.m;
    out[2] = wl_the_model.nsd;
}

void wl_rhs(const double *x, const int64_t *s, const double *p, double *out)
{
    wl_the_model.rhs(x, s, p, out);
}

void wl_events(const double *x, const int64_t *s, const double *p, double *out)
{
    wl_the_model.events(x, s, p, out);
}

void wl_reset(int64_t i, const double *x, const int64_t *s, const double *p, double *x_out,
              int64_t *s_out)
{
    wl_the_model.reset(i, x, s, p, x_out, s_out);
}

/* Timing hook: `count` calls of the vector field (which = 0) or the event functions (1) at
 * the `n_states` states X (n each) with discrete states S (nsd each), in turn, through the
 * function pointers the integrator uses: the per-call cost of the kernels. */
void wl_kernel_loop(int which, int64_t n_states, const double *X, const int64_t *S,
                    const double *p, double *out, int64_t count)
{
    const wl_model *md = &wl_the_model;
    wl_field_fn kernel = which == 0 ? md->rhs : md->events;
    for (int64_t k = 0, j = 0; k < count; k++, j = j + 1 == n_states ? 0 : j + 1)
        kernel(X + j * md->n, S + j * md->nsd, p, out);
}
