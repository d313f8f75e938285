/* analytic: Dormand-Prince 5(4) segment solver with dense output and event location, as
 * MATLAB's ode45 (Dormand & Prince 1980; dense output of Hairer, Norsett & Wanner, Solving
 * ODEs I, section II.6, code DOPRI5). Error norm: Hairer's RMS of err_i / (atol + rtol
 * max(|y0_i|, |y1_i|)); MATLAB uses a max norm, so its steps differ slightly.
 *
 * Events: after each accepted step every event function g = a . y + c is checked for a sign
 * change between the step ends and, when both ends are positive, for a dip inside the step by
 * the Hermite cubic of g through (g, g') at both ends (g' = a . f(y) is exact). A root is
 * bracketed on the dense output and refined by the Illinois method; the state there comes
 * from a fresh Dormand-Prince step of the bracketed length (fifth order, not the fourth of
 * the interpolant). */
#include "analytic_internal.h"

#include <math.h>
#include <string.h>

/* Butcher tableau of DOPRI5 */
/* (the nodes c_i are not needed: the right-hand side does not depend on t) */
static const double A21 = 1.0 / 5;
static const double A31 = 3.0 / 40, A32 = 9.0 / 40;
static const double A41 = 44.0 / 45, A42 = -56.0 / 15, A43 = 32.0 / 9;
static const double A51 = 19372.0 / 6561, A52 = -25360.0 / 2187, A53 = 64448.0 / 6561,
                    A54 = -212.0 / 729;
static const double A61 = 9017.0 / 3168, A62 = -355.0 / 33, A63 = 46732.0 / 5247,
                    A64 = 49.0 / 176, A65 = -5103.0 / 18656;
static const double A71 = 35.0 / 384, A73 = 500.0 / 1113, A74 = 125.0 / 192,
                    A75 = -2187.0 / 6784, A76 = 11.0 / 84;
static const double E1 = 71.0 / 57600, E3 = -71.0 / 16695, E4 = 71.0 / 1920,
                    E5 = -17253.0 / 339200, E6 = 22.0 / 525, E7 = -1.0 / 40;
/* dense output coefficients (DOPRI5 contd5) */
static const double D1 = -12715105075.0 / 11282082432.0, D3 = 87487479700.0 / 32700410799.0,
                    D4 = -10690763975.0 / 1880347072.0, D5 = 701980252875.0 / 199316789632.0,
                    D6 = -1453857185.0 / 822651844.0, D7 = 69997945.0 / 29380423.0;

typedef struct Step {
    double y0[Y_N], y1[Y_N];
    double k[7][Y_N];
    double h;
    double rc[5][Y_N]; /* dense output coefficients */
} Step;

/* one DOPRI5 step of size h from y0 with k[0] = f(y0) given; returns the error norm */
static double dp_step(const Dynamics* d, Step* s, double h, double rtol, double atol)
{
    double yt[Y_N];
    const double* y = s->y0;
    double(*k)[Y_N] = s->k;
    for (int i = 0; i < Y_N; i++)
        yt[i] = y[i] + h * A21 * k[0][i];
    mole_dynamics_rhs(d, yt, k[1]);
    for (int i = 0; i < Y_N; i++)
        yt[i] = y[i] + h * (A31 * k[0][i] + A32 * k[1][i]);
    mole_dynamics_rhs(d, yt, k[2]);
    for (int i = 0; i < Y_N; i++)
        yt[i] = y[i] + h * (A41 * k[0][i] + A42 * k[1][i] + A43 * k[2][i]);
    mole_dynamics_rhs(d, yt, k[3]);
    for (int i = 0; i < Y_N; i++)
        yt[i] = y[i] + h * (A51 * k[0][i] + A52 * k[1][i] + A53 * k[2][i] + A54 * k[3][i]);
    mole_dynamics_rhs(d, yt, k[4]);
    for (int i = 0; i < Y_N; i++)
        yt[i] = y[i] + h * (A61 * k[0][i] + A62 * k[1][i] + A63 * k[2][i] + A64 * k[3][i] +
                            A65 * k[4][i]);
    mole_dynamics_rhs(d, yt, k[5]);
    for (int i = 0; i < Y_N; i++)
        s->y1[i] = y[i] + h * (A71 * k[0][i] + A73 * k[2][i] + A74 * k[3][i] + A75 * k[4][i] +
                               A76 * k[5][i]);
    mole_dynamics_rhs(d, s->y1, k[6]);
    double sum = 0.0;
    for (int i = 0; i < Y_N; i++) {
        double e = h * (E1 * k[0][i] + E3 * k[2][i] + E4 * k[3][i] + E5 * k[4][i] +
                        E6 * k[5][i] + E7 * k[6][i]);
        double sc = atol + rtol * fmax(fabs(y[i]), fabs(s->y1[i]));
        sum += (e / sc) * (e / sc);
    }
    s->h = h;
    return sqrt(sum / Y_N);
}

static void dense_prepare(Step* s)
{
    for (int i = 0; i < Y_N; i++) {
        double dy = s->y1[i] - s->y0[i], bspl = s->h * s->k[0][i] - dy;
        s->rc[0][i] = s->y0[i];
        s->rc[1][i] = dy;
        s->rc[2][i] = bspl;
        s->rc[3][i] = dy - s->h * s->k[6][i] - bspl;
        s->rc[4][i] = s->h * (D1 * s->k[0][i] + D3 * s->k[2][i] + D4 * s->k[3][i] +
                              D5 * s->k[4][i] + D6 * s->k[5][i] + D7 * s->k[6][i]);
    }
}

static void dense_eval(const Step* s, double th, double y[Y_N])
{
    double th1 = 1.0 - th;
    for (int i = 0; i < Y_N; i++)
        y[i] = s->rc[0][i] +
               th * (s->rc[1][i] + th1 * (s->rc[2][i] + th * (s->rc[3][i] + th1 * s->rc[4][i])));
}

static double ev_value(const EventFn* e, const double y[Y_N])
{
    double g = e->c;
    for (int i = 0; i < Y_N; i++)
        g += e->a[i] * y[i];
    if (e->nl != 0) /* Smith's original tip damping in a force event */
        g += e->nl * (y[Y_X2] - e->nl_surface) * y[Y_V2];
    return g;
}

static double ev_scale(const EventFn* e, const double y[Y_N])
{
    double s = fabs(e->c);
    for (int i = 0; i < Y_N; i++)
        s += fabs(e->a[i] * y[i]);
    if (e->nl != 0)
        s += fabs(e->nl * (y[Y_X2] - e->nl_surface) * y[Y_V2]);
    return s;
}

static double dense_g(const Step* s, const EventFn* e, double th)
{
    double y[Y_N];
    dense_eval(s, th, y);
    return ev_value(e, y);
}

/* Illinois regula falsi for the root of g on [a, b] with g(a) > 0 >= g(b), in theta */
static double illinois(const Step* s, const EventFn* e, double a, double ga, double b, double gb)
{
    int side = 0;
    for (int it = 0; it < 200 && b - a > 1e-15; it++) {
        double c = (a * gb - b * ga) / (gb - ga);
        if (!(c > a && c < b))
            c = 0.5 * (a + b);
        double gc = dense_g(s, e, c);
        if (gc > 0) {
            a = c, ga = gc;
            if (side == 1)
                gb *= 0.5;
            side = 1;
        } else {
            b = c, gb = gc;
            if (side == -1)
                ga *= 0.5;
            side = -1;
        }
    }
    return b;
}

/* the stationary points in (0, 1) of the Hermite cubic through (g0, d0) and (g1, d1),
 * derivatives scaled by the step; returns how many */
static int hermite_stationary(double g0, double d0, double g1, double d1, double th[2])
{
    double qa = 6 * g0 + 3 * d0 - 6 * g1 + 3 * d1, qb = -6 * g0 - 4 * d0 + 6 * g1 - 2 * d1;
    double cand[2];
    int nc = 0, n = 0;
    if (fabs(qa) > 1e-300) {
        double disc = qb * qb - 4 * qa * d0;
        if (disc >= 0) {
            double sq = sqrt(disc);
            cand[nc++] = (-qb - sq) / (2 * qa);
            cand[nc++] = (-qb + sq) / (2 * qa);
        }
    } else if (fabs(qb) > 1e-300) {
        cand[nc++] = -d0 / qb;
    }
    for (int i = 0; i < nc; i++)
        if (cand[i] > 0 && cand[i] < 1)
            th[n++] = cand[i];
    if (n == 2 && th[1] < th[0]) {
        double tmp = th[0];
        th[0] = th[1];
        th[1] = tmp;
    }
    return n;
}

/* the earliest theta in [0, 1] where g reaches zero inside the step, or -1 */
static double find_crossing(const Step* s, const EventFn* e)
{
    double g0 = ev_value(e, s->y0), g1 = ev_value(e, s->y1);
    double noise = 1e-12 * fmax(ev_scale(e, s->y0), ev_scale(e, s->y1));
    double d0 = 0, d1 = 0;
    for (int i = 0; i < Y_N; i++) {
        d0 += e->a[i] * s->k[0][i] * s->h;
        d1 += e->a[i] * s->k[6][i] * s->h;
    }
    if (g0 <= noise) {
        /* g starts at zero (the housing's velocity as it starts to slip): if the dense output
         * goes below the noise floor before it rises above it the event is immediate;
         * otherwise only a later return below zero counts. An event the physics moves off
         * its zero (leave_start: a resting contact that let go opens with the cube of time)
         * is immediate only if it goes below zero by more than the residue of the
         * transition, 1e-6 of its scale, before it rises */
        double a = -1.0, ga = 0.0;
        double floor_neg = e->leave_start ? fmax(noise, 1e-6 * ev_scale(e, s->y0)) : noise;
        for (int j = 1; j <= 16; j++) {
            double th = j / 16.0, gt = j == 16 ? g1 : dense_g(s, e, th);
            if (gt > noise) {
                a = th, ga = gt;
            } else if (a >= 0 ? gt < -noise : gt < -floor_neg) {
                /* heading up at the start (a slow rebound) but down by the first sample: the
                 * whole excursion lies before it; halve towards the start to find it */
                for (double tt = 0.5 * th; a < 0 && d0 > noise && tt > 1e-12; tt *= 0.5) {
                    double gtt = dense_g(s, e, tt);
                    if (gtt > noise)
                        a = tt, ga = gtt;
                }
                return a < 0 ? 0.0 : illinois(s, e, a, ga, th, gt);
            }
        }
        return -1.0;
    }
    if (g1 <= 0)
        return illinois(s, e, 0.0, g0, 1.0, g1);
    /* both ends positive: a dip inside the step shows in the Hermite cubic's minimum */
    double th[2];
    int n = hermite_stationary(g0, d0, g1, d1, th);
    for (int i = 0; i < n; i++) {
        double gm = dense_g(s, e, th[i]);
        if (gm <= 0)
            return illinois(s, e, 0.0, g0, th[i], gm);
    }
    return -1.0;
}

/* the dashpots' power v^T C v at a state */
static double dashpot_power(const Dynamics* d, const double y[Y_N])
{
    double pw = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            pw += y[3 + i] * d->C[i][j] * y[3 + j];
    if (d->nl_tip != 0) /* Smith's original tip damping */
        pw += d->nl_tip * (y[Y_X2] - d->nl_surface) * y[Y_V2] * y[Y_V2];
    return pw;
}

/* the dashpots' work over theta in [0, th] of the step: 3-point Gauss-Legendre on the dense
 * output (degree 5 exact, the interpolant's own order) */
static double dashpot_step_work(const Dynamics* d, const Step* s, double th)
{
    static const double node[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
    static const double weight[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    double sum = 0.0, y[Y_N];
    for (int q = 0; q < 3; q++) {
        dense_eval(s, 0.5 * th * (1.0 + node[q]), y);
        sum += weight[q] * dashpot_power(d, y);
    }
    return 0.5 * th * s->h * sum;
}

MoleStatus mole_rk45_segment(void* ctx, const Dynamics* d, const EventFn* ev, int nev,
                             double t0, const double y0[Y_N], double t_limit,
                             MoleTrajectory* traj, SegmentResult* res, MoleError* err)
{
    Rk45Options* o = ctx;
    Step s;
    double t = t0;
    memcpy(s.y0, y0, sizeof s.y0);
    mole_dynamics_rhs(d, s.y0, s.k[0]);
    double h = o->h;
    if (!(h > 0)) {
        /* starting step from the scale of the fastest mode: 1 / sqrt(max K / M) */
        double wmax = 0;
        for (int i = 0; i < 3; i++)
            wmax = fmax(wmax, d->K[i][i] / d->mass[i]);
        h = 0.01 * pow(o->rtol, 0.2) / fmax(sqrt(wmax), 1.0);
    }
    long steps = 0;
    bool damped = mole_dynamics_damped(d);
    res->damping = 0.0;
    res->fired = -1;
    res->extremum_count = 0; /* extrema are returned as terminal events: the driver restarts */
    while (t < t_limit) {
        /* the budget is the stroke's: a stroke of many regimes (10,000 at most) must not
         * take it once per regime (measured: one ran 300 s of CPU without an end) */
        if (++steps + o->spent > o->max_steps) {
            o->spent += steps;
            return mole_error(err, MOLE_ERR_LIMIT, "rk45 took more than %ld steps by t = %g s",
                              o->max_steps, t);
        }
        double hs = fmin(h, t_limit - t);
        double en = dp_step(d, &s, hs, o->rtol, o->atol);
        if (!isfinite(en))
            return mole_error(err, MOLE_ERR_DIVERGED, "rk45 state is not finite at t = %g s", t);
        double fac = en > 0 ? 0.9 * pow(en, -0.2) : 5.0;
        fac = fmin(5.0, fmax(0.2, fac));
        if (en > 1.0) {
            h = hs * fmax(0.2, fac);
            if (h < 1e-15 * (1.0 + fabs(t)))
                return mole_error(err, MOLE_ERR_DIVERGED, "rk45 step underflow at t = %g s", t);
            continue;
        }
        dense_prepare(&s);
        int first = -1;
        double th_first = 2.0;
        for (int k = 0; k < nev; k++) {
            double th = find_crossing(&s, &ev[k]);
            if (th >= 0 && th < th_first) {
                th_first = th;
                first = k;
            }
        }
        double t_end = first >= 0 ? t + th_first * hs : t + hs;
        if (damped)
            res->damping += dashpot_step_work(d, &s, first >= 0 ? th_first : 1.0);
        if (traj) {
            double ys[Y_N];
            for (double ts = mole_traj_next_time(traj);
                 ts < t_end && traj->count < traj->capacity; ts = mole_traj_next_time(traj)) {
                dense_eval(&s, (ts - t) / hs, ys);
                mole_traj_push(traj, ts, ys, NULL);
            }
        }
        if (first >= 0) {
            /* the state at the event from a fresh step of the bracketed length */
            if (th_first > 0) {
                Step e = s;
                dp_step(d, &e, th_first * hs, o->rtol, o->atol);
                memcpy(res->y, e.y1, sizeof res->y);
            } else {
                memcpy(res->y, s.y0, sizeof res->y);
            }
            res->fired = first;
            res->t = t_end;
            res->steps = steps;
            o->spent += steps;
            o->h = hs;
            return MOLE_OK;
        }
        t += hs;
        memcpy(s.y0, s.y1, sizeof s.y0);
        memcpy(s.k[0], s.k[6], sizeof s.k[0]);
        h = hs * fac;
    }
    res->t = t_limit;
    memcpy(res->y, s.y0, sizeof res->y);
    res->steps = steps;
    o->spent += steps;
    o->h = h;
    return MOLE_OK;
}
