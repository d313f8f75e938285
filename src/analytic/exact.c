/* analytic: the closed-form segment solver.
 *
 * In one regime the active bodies obey M x'' = F - K x (constant F), so in the mass-weighted
 * modal coordinates eta = V^T M^(1/2) x of A = M^(-1/2) K M^(-1/2) every mode is either a
 * harmonic oscillator with a constant load or, for a zero eigenvalue (a free housing or a
 * free hammer), a uniformly accelerated coordinate. Each event function g = a . y + c then
 * reads g(tau) = p0 + p1 tau + p2 tau^2 + sum_k (A_k cos w_k tau + B_k sin w_k tau).
 *
 * Root location: with L2 >= |g''| everywhere, g(tau + h) >= g + g' h - L2 h^2 / 2, so g stays
 * positive for h below the first root of that parabola; stepping by it can never jump over a
 * root (a short dip below zero is found) and never reports one that is not there (a near
 * miss stays positive and is stepped past). Close to a simple root the steps converge
 * quadratically. Zeros at the start of a regime (the housing's velocity when it starts to
 * slip) are stepped off with the second or third derivative (L3 >= |g'''|). Such a g is then
 * evaluated as its Taylor start, value and slope computed directly from the state (a . y0 + c
 * and a . f(y0)), plus the modal remainder (cos - 1 written as -2 sin^2, and sin - w tau),
 * whose rounding shrinks with tau: the modal sum's own rounding, of the size of its largest
 * term, and its slope error (the eigenvectors' rounding) would otherwise hide the rise of a
 * housing that starts to slip and take the slip's own zero for the stop (issue 13). */
#include "analytic_internal.h"

#include <math.h>
#include <string.h>

#define NOISE_REL MOLE_NOISE_REL /* analytic_internal.h */
#define LEAVE_REL MOLE_LEAVE_REL
#define MAX_EVALS 1000000L

typedef struct Modal {
    int n;              /* number of active bodies */
    int dof[3];         /* their indices */
    double T[3][3];     /* x_dof[i] = sum_k T[i][k] eta_k: V / sqrt(M) */
    bool zero[3];       /* mode k has a zero eigenvalue */
    double omega[3];    /* rad/s */
    /* oscillating mode: eta = P + C cos(w tau) + S sin(w tau);
     * zero mode: eta = P + C tau + S tau^2 / 2 (P, C, S = eta0, eta'0, load) */
    double P[3], C[3], S[3];
    double y0[Y_N];     /* state at tau = 0 (inactive bodies keep it) */
    /* resting contacts: body b moves with its group's carrier rep[b] (mode row idx[b]) at
     * the constant offset off[b]; act[b]: b moves at all */
    int rep[3], idx[3];
    double off[3];
    bool act[3];
    bool tied; /* some body moves with another's group */
    bool all_free; /* every body active and untied: an event's terms are all modal */
} Modal;

/* g(tau) = p0 + p1 tau + p2 tau^2 + sum_k A_k cos + B_k sin */
typedef struct GForm {
    double p0, p1, p2;
    double A[3], B[3];
    double R[3];        /* sqrt(A^2 + B^2) */
    double L2;          /* bound on |g''| (gform_bound: on |g'''| and |g''''|) */
    double scale;       /* magnitude of the terms, for the noise floor */
    int osc[3], nosc;   /* the oscillating modes with a term in g (A or B non-zero) */
    /* increment form (g starts at zero): g = g0 + g1 tau + p2 tau^2 + sum_k A_k (cos - 1) +
     * B_k (sin - w tau), g0 = a . y0 + c and g1 = a . f(y0) computed directly, scale0 the
     * rounding size of g0 */
    bool increment;
    double g0, g1, scale0;
} GForm;

/* cyclic Jacobi on the leading n x n block; inlined with n a constant (2 or 3), so the
 * compiler unrolls every loop: the 2 x 2 case is then the closed-form rotation (and its check
 * of the residue) with the same arithmetic, bit for bit, as the general loop */
static inline void jacobi(int n, double A[3][3], double lambda[3], double V[3][3])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            V[i][j] = i == j ? 1.0 : 0.0;
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = 0.0, diag = 0.0;
        for (int i = 0; i < n; i++) {
            diag += A[i][i] * A[i][i];
            for (int j = i + 1; j < n; j++)
                off += A[i][j] * A[i][j];
        }
        if (off <= 1e-34 * diag || off == 0.0)
            break;
        for (int p = 0; p < n; p++) {
            for (int q = p + 1; q < n; q++) {
                if (A[p][q] == 0.0)
                    continue;
                /* Jacobi rotation zeroing A[p][q] (Golub & Van Loan 8.5.2) */
                double theta = (A[q][q] - A[p][p]) / (2.0 * A[p][q]);
                double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < n; k++) {
                    double akp = A[k][p], akq = A[k][q];
                    A[k][p] = c * akp - s * akq;
                    A[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < n; k++) {
                    double apk = A[p][k], aqk = A[q][k];
                    A[p][k] = c * apk - s * aqk;
                    A[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < n; k++) {
                    double vkp = V[k][p], vkq = V[k][q];
                    V[k][p] = c * vkp - s * vkq;
                    V[k][q] = s * vkp + c * vkq;
                }
            }
        }
    }
    for (int i = 0; i < n; i++)
        lambda[i] = A[i][i];
}

void mole_sym_eigen(int n, const double Ain[3][3], double lambda[3], double V[3][3])
{
    double A[3][3];
    memcpy(A, Ain, sizeof A);
    if (n == 2)
        jacobi(2, A, lambda, V);
    else if (n == 3)
        jacobi(3, A, lambda, V);
    else
        jacobi(n, A, lambda, V);
}

/* the eigen-decomposition of A, reused when a recent regime had the same A (MOLE_EIGEN_CACHE) */
static void eigen_cached(ExactCache* cache, int n, const double A[3][3], double lambda[3],
                         double V[3][3])
{
    if (!cache) {
        mole_sym_eigen(n, A, lambda, V);
        return;
    }
    /* the newest entries first: a regime met again is most often the last one. A is compared
     * bit for bit; its first entry alone (an inlined 8-byte compare) turns most others away */
    for (int age = 1; age <= MOLE_EIGEN_CACHE; age++) {
        int e = cache->next - age < 0 ? cache->next - age + MOLE_EIGEN_CACHE : cache->next - age;
        if (cache->valid[e] && cache->n[e] == n &&
            memcmp(&cache->A[e][0][0], &A[0][0], sizeof(double)) == 0 &&
            memcmp(cache->A[e], A, sizeof cache->A[e]) == 0) {
            memcpy(lambda, cache->lambda[e], sizeof cache->lambda[e]);
            memcpy(V, cache->V[e], sizeof cache->V[e]);
            return;
        }
    }
    mole_sym_eigen(n, A, lambda, V);
    int e = cache->next;
    cache->next = (e + 1) % MOLE_EIGEN_CACHE;
    cache->n[e] = n;
    memcpy(cache->A[e], A, sizeof cache->A[e]);
    memcpy(cache->lambda[e], lambda, sizeof cache->lambda[e]);
    memcpy(cache->V[e], V, sizeof cache->V[e]);
    cache->valid[e] = true;
}

/* false when the decomposition is not finite (a mass or stiffness so extreme that
 * K / M overflows, e.g. M0 = 1e-300 kg against k1 = 8500 N/m) */
static bool modal_init(ExactCache* cache, const Dynamics* d, const double y0[Y_N], Modal* m)
{
    /* every field is written below (the mode tables for the n modes the regime has) */
    m->n = 0;
    memcpy(m->y0, y0, sizeof m->y0);
    for (int i = 0; i < 3; i++) {
        m->rep[i] = mole_dyn_rep(d, i);
        m->act[i] = d->active[m->rep[i]];
        m->off[i] = y0[i] - y0[m->rep[i]];
        if (m->act[i] && m->rep[i] == i) {
            m->idx[i] = m->n;
            m->dof[m->n++] = i;
        }
    }
    for (int i = 0; i < 3; i++)
        m->idx[i] = m->idx[m->rep[i]];
    int n = m->n;
    bool tied = d->follow[0] || d->follow[1] || d->follow[2];
    m->tied = tied;
    m->all_free = n == 3;
    double sq[3], A[3][3] = {{0}}, Fe[3], Kr[3][3];
    for (int i = 0; i < n; i++) {
        int bi = m->dof[i];
        /* a group's mass and load: its carrier first, then the bodies tied to it */
        int member[3], nm = 0;
        member[nm++] = bi;
        for (int b = 0; tied && b < 3; b++)
            if (b != bi && m->act[b] && m->rep[b] == bi)
                member[nm++] = b;
        double mass = 0.0;
        Fe[i] = 0.0;
        for (int q = 0; q < nm; q++) {
            int b = member[q];
            mass = q == 0 ? d->mass[b] : mass + d->mass[b];
            /* load of the body, with the inactive bodies' springs folded in (and the
             * tied bodies' offsets) */
            double fb = d->F[b];
            for (int j = 0; j < 3; j++) {
                if (!m->act[j])
                    fb -= d->K[b][j] * y0[j];
                else if (m->rep[j] != j)
                    fb -= d->K[b][j] * m->off[j];
            }
            Fe[i] = q == 0 ? fb : Fe[i] + fb;
        }
        sq[i] = sqrt(mass);
    }
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < n; j++) {
            /* a group's stiffness: the sum over its members' rows and columns */
            Kr[i][j] = d->K[m->dof[i]][m->dof[j]];
            for (int b = 0; tied && b < 3; b++)
                for (int c = 0; c < 3; c++)
                    if ((b != m->dof[i] || c != m->dof[j]) && m->act[b] && m->act[c] &&
                        m->rep[b] == m->dof[i] && m->rep[c] == m->dof[j])
                        Kr[i][j] += d->K[b][c];
            A[i][j] = Kr[i][j] / (sq[i] * sq[j]);
        }
    }
    double lambda[3], V[3][3];
    eigen_cached(cache, n, (const double(*)[3])A, lambda, V);
    /* the scale of the eigenvalues: the largest, or, when every one is at rounding level (a
     * single group of all three bodies, whose springs are internal and cancel to a residue),
     * the stiffness over the mass they came from */
    double lmax = 0.0;
    for (int k = 0; k < n; k++)
        lmax = mole_max(fabs(lambda[k]), lmax); /* a NaN eigenvalue leaves lmax, as fmax */
    if (tied) {
        double kmax = 0.0, mmin = INFINITY;
        for (int b = 0; b < 3; b++) {
            mmin = fmin(mmin, d->mass[b]);
            for (int c = 0; c < 3; c++)
                kmax = fmax(kmax, fabs(d->K[b][c]));
        }
        lmax = fmax(lmax, kmax / mmin);
    }
    memset(m->T, 0, sizeof m->T); /* the columns of missing modes stay zero (gform_init) */
    for (int k = 0; k < n; k++) {
        double eta = 0, deta = 0, load = 0;
        for (int i = 0; i < n; i++) {
            int bi = m->dof[i];
            m->T[i][k] = V[i][k] / sq[i];
            eta += V[i][k] * sq[i] * y0[bi];
            deta += V[i][k] * sq[i] * y0[3 + bi];
            load += V[i][k] * Fe[i] / sq[i];
        }
        /* K is positive semi-definite; eigenvalues at rounding level are rigid modes */
        m->zero[k] = !(lambda[k] > 1e-10 * lmax);
        if (m->zero[k]) {
            m->omega[k] = 0.0;
            m->P[k] = eta;
            m->C[k] = deta;
            m->S[k] = load;
        } else {
            double w = sqrt(lambda[k]);
            m->omega[k] = w;
            m->P[k] = load / lambda[k];
            m->C[k] = eta - m->P[k];
            m->S[k] = deta / w;
        }
        /* all finite, without a branch each: x - x is 0 for a finite x, NaN otherwise */
        double nf = (m->P[k] - m->P[k]) + (m->C[k] - m->C[k]) + (m->S[k] - m->S[k]) +
                    (m->omega[k] - m->omega[k]);
        for (int i = 0; i < n; i++)
            nf += m->T[i][k] - m->T[i][k];
        if (!(nf == 0.0))
            return false;
    }
    return true;
}

/* cos and sin of the modes' phases at tau as the marcher's last evaluation computed them
 * (have[k]: mode k was among them): an event's state is taken where its function was last
 * evaluated, so its trigonometry is known there */
typedef struct TrigMemo {
    double tau;
    double c[3], s[3];
    bool have[3];
} TrigMemo;

/* memo: nullable, used where it holds tau's values */
static void modal_trig(const Modal* m, double tau, const TrigMemo* memo, double c[3], double s[3])
{
    bool known = memo && memo->tau == tau;
    for (int k = 0; k < m->n; k++) {
        if (m->zero[k]) {
            c[k] = s[k] = 0.0;
        } else if (known && memo->have[k]) {
            c[k] = memo->c[k];
            s[k] = memo->s[k];
        } else {
            double ph = m->omega[k] * tau;
            c[k] = cos(ph);
            s[k] = sin(ph);
        }
    }
}

/* the velocity of body b at tau alone, by modal_state's arithmetic (the terms it leaves out
 * are exact zeros) */
static double modal_velocity(const Modal* m, double tau, int b)
{
    if (!m->act[b])
        return m->y0[3 + b];
    int i = m->idx[b]; /* a tied body moves with its carrier's row */
    double v = 0;
    for (int k = 0; k < m->n; k++) {
        if (m->T[i][k] == 0.0)
            continue;
        double deta;
        if (m->zero[k]) {
            deta = m->C[k] + m->S[k] * tau;
        } else {
            double w = m->omega[k], ph = w * tau;
            deta = w * (m->S[k] * cos(ph) - m->C[k] * sin(ph));
        }
        v += m->T[i][k] * deta;
    }
    return v;
}

/* the housing's velocity at the i-th extremum of ev passed in this segment, NAN where ev
 * says the driver does not take it */
static double extremum_velocity(const Modal* m, const EventFn* ev, double tau, int i)
{
    return ev->first_unused == (i % 2 == 0) ? NAN : modal_velocity(m, tau, 2);
}

/* memo: nullable (modal_trig) */
static void modal_state(const Modal* m, double tau, const TrigMemo* memo, double y[Y_N])
{
    double c[3], s[3], eta[3], deta[3];
    modal_trig(m, tau, memo, c, s);
    for (int k = 0; k < m->n; k++) {
        if (m->zero[k]) {
            eta[k] = m->P[k] + m->C[k] * tau + 0.5 * m->S[k] * tau * tau;
            deta[k] = m->C[k] + m->S[k] * tau;
        } else {
            double w = m->omega[k];
            eta[k] = m->P[k] + m->C[k] * c[k] + m->S[k] * s[k];
            deta[k] = w * (m->S[k] * c[k] - m->C[k] * s[k]);
        }
    }
    memcpy(y, m->y0, sizeof(double) * Y_N);
    for (int i = 0; i < m->n; i++) {
        int bi = m->dof[i];
        double x = 0, v = 0;
        for (int k = 0; k < m->n; k++) {
            x += m->T[i][k] * eta[k];
            v += m->T[i][k] * deta[k];
        }
        y[bi] = x;
        y[3 + bi] = v;
    }
    for (int b = 0; b < 3; b++) {
        if (m->act[b] && m->rep[b] != b) {
            y[b] = y[m->rep[b]] + m->off[b];
            y[3 + b] = y[3 + m->rep[b]];
        }
    }
}

static void gform_init(const Modal* m, const EventFn* ev, GForm* g)
{
    g->p0 = ev->c;
    g->p1 = g->p2 = 0.0;
    g->L2 = 0.0;
    g->scale = fabs(ev->c);
    g->nosc = 0;
    g->increment = false;
    /* the event's terms on the mode rows, al_k = sum ax T[rx][k] and be_k = sum av T[rv][k]:
     * the carriers in row (= body) order, then the tied bodies. Coefficients that are zero
     * are left out (an event names one to four of the six): they would add exact zeros. */
    double ax[3], av[3];
    int rx[3], rv[3], nx = 0, nv = 0;
    for (int b = 0; b < 3; b++) {
        if (!m->act[b] || m->rep[b] != b)
            continue;
        if (ev->a[b] != 0.0)
            ax[nx] = ev->a[b], rx[nx++] = m->idx[b];
        if (ev->a[3 + b] != 0.0)
            av[nv] = ev->a[3 + b], rv[nv++] = m->idx[b];
    }
    if (!m->all_free) {
        for (int b = 0; m->tied && b < 3; b++) {
            if (!m->act[b] || m->rep[b] == b)
                continue;
            if (ev->a[b] != 0.0)
                ax[nx] = ev->a[b], rx[nx++] = m->idx[b];
            if (ev->a[3 + b] != 0.0)
                av[nv] = ev->a[3 + b], rv[nv++] = m->idx[b];
        }
        for (int j = 0; j < Y_N; j++) {
            if (ev->a[j] == 0.0)
                continue;
            if (!m->act[j % 3]) {
                g->p0 += ev->a[j] * m->y0[j];
                g->scale += fabs(ev->a[j] * m->y0[j]);
            } else if (j < 3 && m->rep[j] != j) {
                g->p0 += ev->a[j] * m->off[j]; /* a tied body: its carrier plus the offset */
                g->scale += fabs(ev->a[j] * m->off[j]);
            }
        }
    }
    /* every mode at once (T's unused columns are zero), each in the order above */
    double alk[3] = {0, 0, 0}, bek[3] = {0, 0, 0};
    for (int q = 0; q < nx; q++)
        for (int k = 0; k < 3; k++)
            alk[k] += ax[q] * m->T[rx[q]][k];
    for (int q = 0; q < nv; q++)
        for (int k = 0; k < 3; k++)
            bek[k] += av[q] * m->T[rv[q]][k];
    for (int k = 0; k < 3; k++)
        g->A[k] = g->B[k] = g->R[k] = 0.0;
    for (int k = 0; k < m->n; k++) {
        double al = alk[k], be = bek[k];
        if (m->zero[k]) {
            g->p0 += al * m->P[k] + be * m->C[k];
            g->p1 += al * m->C[k] + be * m->S[k];
            g->p2 += 0.5 * al * m->S[k];
            g->scale += fabs(al * m->P[k]) + fabs(be * m->C[k]);
        } else {
            double w = m->omega[k];
            g->p0 += al * m->P[k];
            g->A[k] = al * m->C[k] + be * w * m->S[k];
            g->B[k] = al * m->S[k] - be * w * m->C[k];
            double R = sqrt(g->A[k] * g->A[k] + g->B[k] * g->B[k]);
            g->R[k] = R;
            g->L2 += w * w * R;
            g->scale += fabs(al * m->P[k]) + R;
            if (g->A[k] != 0.0 || g->B[k] != 0.0)
                g->osc[g->nosc++] = k;
        }
    }
    g->L2 += 2.0 * fabs(g->p2);
}

/* the bounds L3 >= |g'''| (order 3) and L4 >= |g''''| (order 4), summed as L2 is: only a
 * step off a zero needs them */
static double gform_bound(const Modal* m, const GForm* g, int order)
{
    double L = 0.0;
    for (int k = 0; k < m->n; k++) {
        if (m->zero[k])
            continue;
        double w = m->omega[k];
        L += order == 3 ? w * w * w * g->R[k] : w * w * w * w * g->R[k];
    }
    return L;
}

/* switches g to the increment form: its start value and slope straight from the state */
static void gform_increment(const Dynamics* d, const double y0[Y_N], const EventFn* ev,
                            GForm* g)
{
    double dy[Y_N];
    mole_dynamics_rhs(d, y0, dy);
    g->increment = true;
    g->g0 = ev->c;
    g->scale0 = fabs(ev->c);
    g->g1 = 0.0;
    for (int j = 0; j < Y_N; j++) {
        g->g0 += ev->a[j] * y0[j];
        g->scale0 += fabs(ev->a[j] * y0[j]);
        g->g1 += ev->a[j] * dy[j];
    }
}

/* gform_eval in the increment form (a g that starts at zero; rare: out of line) */
static void gform_eval_increment(const Modal* m, const GForm* g, double tau, double out[4])
{
    double d2 = 2.0 * g->p2;
    double tail = fabs(g->p1 * tau) + fabs(g->p2) * tau * tau;
    double inc = g->g0 + (g->g1 + g->p2 * tau) * tau, dinc = g->g1 + 2.0 * g->p2 * tau;
    double inc_scale = g->scale0;
    for (int i = 0; i < g->nosc; i++) {
        int k = g->osc[i];
        double w = m->omega[k], ph = w * tau;
        double c = tau == 0.0 ? 1.0 : cos(ph), s = tau == 0.0 ? 0.0 : sin(ph);
        double ac = g->A[k] * c + g->B[k] * s;
        d2 -= w * w * ac;
        double sh = sin(0.5 * w * tau), cm1 = -2.0 * sh * sh;
        inc += g->A[k] * cm1 + g->B[k] * (s - w * tau);
        dinc += w * (g->B[k] * cm1 - g->A[k] * s);
        inc_scale += mole_min(w * tau, 2.0) * g->R[k];
    }
    out[0] = inc;
    out[1] = dinc;
    out[2] = d2;
    out[3] = NOISE_REL * (inc_scale + tail);
}

/* g, g', g'' at tau, and the noise floor of g there. Only the modes with a term in g are
 * summed: the others would add exact zeros; at tau = 0 (every event's first look) cos and sin
 * are 1 and 0 without the library's call. Inline: the marcher's loop is mostly this. */
static inline void gform_eval_memo(const Modal* m, const GForm* g, double tau, double out[4],
                                   TrigMemo* memo)
{
    if (g->increment) {
        gform_eval_increment(m, g, tau, out);
        if (memo)
            memo->tau = NAN;
        return;
    }
    if (memo) {
        memo->tau = tau;
        memo->have[0] = memo->have[1] = memo->have[2] = false;
    }
    double v = g->p0 + (g->p1 + g->p2 * tau) * tau, d1 = g->p1 + 2.0 * g->p2 * tau,
           d2 = 2.0 * g->p2;
    double tail = fabs(g->p1 * tau) + fabs(g->p2) * tau * tau;
    for (int i = 0; i < g->nosc; i++) {
        int k = g->osc[i];
        double w = m->omega[k], ph = w * tau;
        double c = tau == 0.0 ? 1.0 : cos(ph), s = tau == 0.0 ? 0.0 : sin(ph);
        double ac = g->A[k] * c + g->B[k] * s;
        v += ac;
        d1 += w * (g->B[k] * c - g->A[k] * s);
        d2 -= w * w * ac;
        if (memo) {
            memo->c[k] = c;
            memo->s[k] = s;
            memo->have[k] = true;
        }
    }
    out[0] = v;
    out[1] = d1;
    out[2] = d2;
    out[3] = NOISE_REL * (g->scale + tail);
}

static inline void gform_eval(const Modal* m, const GForm* g, double tau, double out[4])
{
    gform_eval_memo(m, g, tau, out, NULL);
}

/* the noise floor of g at tau alone, as gform_eval's (no trigonometry needed) */
static double gform_noise(const Modal* m, const GForm* g, double tau)
{
    double sc = g->scale;
    if (g->increment) {
        sc = g->scale0;
        for (int k = 0; k < m->n; k++)
            if (!m->zero[k])
                sc += mole_min(m->omega[k] * tau, 2.0) * g->R[k];
    }
    return NOISE_REL * (sc + fabs(g->p1 * tau) + fabs(g->p2) * tau * tau);
}

static double safe_step(double g, double d1, double L2)
{
    return mole_march_safe_step(g, d1, L2);
}

/* the marcher's first step from tau = 0, where g is v (above its noise floor), as the loop of
 * mole_exact_segment takes it; 0 (the loop looks again and decides) when it is below the time's
 * resolution (4e-16 (1 + tau) there) */
static double first_step(const GForm* g, const double v[4])
{
    double h = safe_step(v[0], v[1], g->L2);
    return h > 4e-16 ? h : 0.0;
}

double mole_march_step_off_zero(const MoleMarchForm* g, const double v[4], bool leave)
{
    double dn = NOISE_REL * (fabs(g->p1) + sqrt(g->L2 * g->scale));
    double ddn = NOISE_REL * g->L2;
    double h = 0.0;
    if (v[2] > ddn) {
        /* curving up: lower bound g + g' h + g'' h^2 / 2 - L3 h^3 / 6, unless the dip before
         * the rise (g' < 0) goes deeper than the noise */
        /* an event that must leave its start (a housing that starts to slip moves off
         * v2 = 0): a small negative slope there is the slip location's rounding (the force
         * reached f to within that event's noise floor), not a dip */
        bool residue = leave && -v[1] <= LEAVE_REL * (fabs(g->p1) + sqrt(g->L2 * g->scale));
        double dip = v[1] < 0 && !residue ? v[1] * v[1] / (2.0 * v[2]) : 0.0;
        double dip_tau = v[1] < 0 ? -v[1] / v[2] : 0.0;
        if (dip <= mole_max(v[3], g->noise(g->modal, g->form, dip_tau)))
            h = g->L3 > 0 ? 1.5 * v[2] / g->L3 : INFINITY;
        for (int it = 0; it < 60 && h > 0 && isfinite(h); it++, h *= 0.5) {
            double lb = v[0] + v[1] * h + 0.5 * v[2] * h * h - g->L3 * h * h * h / 6.0;
            if (lb > mole_max(v[3], g->noise(g->modal, g->form, h)))
                return h;
        }
        if (!(h > 0 && isfinite(h)))
            return h;
        /* a curvature barely above its noise certifies nothing: try the slope */
    }
    if (v[1] > dn) /* heading up: lower bound g + g' h - L2 h^2 / 2 */
        return g->L2 > 0 ? v[1] / g->L2 : INFINITY;
    return 0.0;
}

static double gform_noise_fn(const void* m, const void* g, double tau)
{
    return gform_noise((const Modal*)m, (const GForm*)g, tau);
}

static double step_off_zero(const Modal* m, const GForm* g, const double v[4], bool leave)
{
    MoleMarchForm f = {g->p1, g->L2, gform_bound(m, g, 3), g->scale, gform_noise_fn, m, g};
    return mole_march_step_off_zero(&f, v, leave);
}

/* g''' at tau = 0 */
static double gform_d3(const Modal* m, const GForm* g)
{
    double d3 = 0.0;
    for (int k = 0; k < m->n; k++)
        if (!m->zero[k])
            d3 -= m->omega[k] * m->omega[k] * m->omega[k] * g->B[k];
    return d3;
}

/* an event that physics moves off its zero at the start (leave_start) but whose rise the
 * first or second derivative does not certify (a resting contact that has just let go: the
 * gap opens with the third power of time). The lowest derivative clearly above its noise
 * gives the lower bound sum_j D_j h^j / j! - L h^(n+1) / (n+1)!, lower ones that are
 * negative taken as zero: the transition that started the regime was located where its own
 * function was zero only to its noise floor, which leaves exactly such small lower-order
 * terms (a slip whose force is f to 1e-10 relative, a contact force that is 0 to rounding).
 * 0 if no derivative up to the third rises (the event is immediate). */
static double step_off_leave(const Modal* m, const GForm* g, const double v[4])
{
    double D[4] = {v[0], v[1], v[2], gform_d3(m, g)};
    double noise[4] = {v[3], NOISE_REL * (fabs(g->p1) + sqrt(g->L2 * g->scale)),
                       NOISE_REL * g->L2, NOISE_REL * gform_bound(m, g, 3)};
    double L[5] = {0, 0, g->L2, gform_bound(m, g, 3), gform_bound(m, g, 4)};
    for (int n = 1; n <= 3; n++) {
        if (!(D[n] > noise[n])) {
            if (D[n] < -noise[n] * (LEAVE_REL / NOISE_REL))
                return 0.0; /* a real slope or curvature down: the event is immediate */
            continue;
        }
        double h = L[n + 1] > 0 ? (double)(n + 1) * D[n] / L[n + 1] : INFINITY;
        if (!isfinite(h))
            return h;
        for (int it = 0; it < 60; it++, h *= 0.5) {
            double lb = D[0], hp = 1.0;
            for (int j = 1; j <= n; j++) {
                hp *= h / (double)j;
                lb += (j < n ? fmax(D[j], 0.0) : D[j]) * hp;
            }
            lb -= L[n + 1] * hp * h / (double)(n + 1);
            if (lb > mole_max(v[3], gform_noise(m, g, h)))
                return h;
        }
        return 0.0;
    }
    return 0.0;
}

static void gform_negate(GForm* g)
{
    g->p0 = -g->p0, g->p1 = -g->p1, g->p2 = -g->p2;
    for (int k = 0; k < 3; k++)
        g->A[k] = -g->A[k], g->B[k] = -g->B[k];
}

/* One oscillating mode (issue 14): after the impact the hammer flies free and the housing
 * and suppressor share one mode, so the housing's acceleration (the speed-extremum event)
 * reads g = p0 + p1 tau + R cos(w tau - psi), the rigid modes' p1 and p2 terms zero or below
 * the noise floor. g' = p1 - w R sin(theta), theta = w tau - psi, vanishes where sin(theta) =
 * q = p1 / (w R): g rises to its maxima at theta = asin q + 2 pi n and falls to its minima at
 * pi - asin q + 2 pi n, where cos(theta) = -sqrt(1 - q^2), so its minimum values lie on the
 * line p0 - R sqrt(1 - q^2) + p1 tau. Starting positive, g's first root lies in the first
 * falling piece whose minimum is <= 0, where it is the only one: a certified bracket, found
 * without evaluating g, in which Halley's iteration converges in a step or two from the exact
 * answer acos(-p0 / R) of the flat case. Only the extremum goes this way: its state enters the
 * stroke through v2 at a speed extremum, which does not move with the root's last bits. The
 * stop (g = dir v2, the same shape) stays with the marcher: S = x2 at the stop, and a root
 * polished to the last bit instead of the marcher's (which stops within the noise floor)
 * moved S's 12th digit in 7 of the paper grid's 21,600 groups. */
typedef struct Sinusoid {
    double w, A, B, R, psi; /* the mode: A cos(w tau) + B sin(w tau) = R cos(w tau - psi) */
} Sinusoid;

/* true when g is one sinusoid plus a line (the one oscillating term j, the p2 term below the
 * noise floor over the whole regime) */
static bool gform_sinusoid(const GForm* g, const Modal* m, double tau_limit, Sinusoid* sn)
{
    int j = g->nosc == 1 ? g->osc[0] : -1;
    double span = fmax(tau_limit, 0.0);
    if (j < 0 || !(fabs(g->p2) * span * span <= NOISE_REL * g->scale) || !isfinite(span))
        return false;
    sn->w = m->omega[j];
    sn->A = g->A[j];
    sn->B = g->B[j];
    sn->R = g->R[j];
    sn->psi = atan2(sn->B, sn->A);
    return sn->R > 0;
}

/* Halley's iteration for the single root of a falling g in [lo, hi] (g(lo) > 0 >= g(hi)),
 * from x; a step that leaves the bracket bisects instead. *evals counts the evaluations. */
static double halley_root(const Modal* m, const GForm* g, double lo, double hi, double x,
                          long* evals)
{
    for (int it = 0; it < 100; it++) {
        double v[4];
        gform_eval(m, g, x, v);
        ++*evals;
        if (v[0] == 0.0)
            return x;
        if (v[0] > 0)
            lo = x;
        else
            hi = x;
        double den = 2.0 * v[1] * v[1] - v[0] * v[2];
        double xn = den != 0.0 ? x - 2.0 * v[0] * v[1] / den : 0.5 * (lo + hi);
        double tol = 4e-16 * (1.0 + fabs(x));
        if (fabs(xn - x) <= tol) /* converged: a step below the time's resolution */
            return fmin(fmax(xn, lo), hi);
        if (!(xn > lo && xn < hi))
            xn = 0.5 * (lo + hi);
        if (!(hi - lo > tol))
            return xn;
        x = xn;
    }
    return x;
}

/* the bracket of g's first root after tau0, g a sinusoid plus a line positive at tau0 -- or,
 * `from_root`, rising from a root at tau0: g is certified positive on [tau0, br->lo] and falls
 * through its only root in [br->lo, br->hi]; br->x starts Halley there. Returns false when g
 * has no root before tau_limit (br->lo = INFINITY) or, br->lo < 0, when the shape certifies
 * nothing (a root at a tangency) and the marcher takes over. */
typedef struct Bracket {
    double lo, hi, x; /* s */
} Bracket;

static bool sinusoid_bracket(const GForm* g, const Sinusoid* sn, double tau0, double tau_limit,
                             bool from_root, Bracket* br)
{
    br->lo = -1.0;
    double q = g->p1 / (sn->w * sn->R);
    if (!(fabs(q) < 1.0)) {
        /* monotone: falling (p1 < 0) to below the upper bound p0 + R + p1 tau's root */
        if (from_root)
            return false;
        if (g->p1 >= 0) {
            br->lo = INFINITY;
            return false;
        }
        br->lo = tau0;
        br->hi = (g->p0 + sn->R + NOISE_REL * g->scale) / -g->p1;
        br->x = 0.5 * (br->lo + br->hi);
        if (!(br->hi > tau0))
            br->lo = -1.0; /* g is not positive at tau0 after all */
        return br->lo >= 0;
    }
    const double two_pi = 2.0 * MOLE_PI;
    double as = asin(q), rc = sqrt(1.0 - q * q);
    double theta0 = sn->w * tau0 - sn->psi;
    /* the first minimum after tau0; the maximum before it opens its falling piece */
    double n = ceil((theta0 - (MOLE_PI - as)) / two_pi);
    if (MOLE_PI - as + two_pi * n <= theta0)
        n += 1.0;
    double gmin0 = g->p0 - sn->R * rc;
    for (int piece = 0; piece < 8; piece++) {
        double th_max = as + two_pi * n, th_min = MOLE_PI - as + two_pi * n;
        double t_max = (th_max + sn->psi) / sn->w, t_min = (th_min + sn->psi) / sn->w;
        if (from_root && piece == 0 && !(th_max > theta0 + 1e-9))
            return false; /* the root at tau0 was not a clean crossing */
        double lo = fmax(t_max, tau0);
        if (lo > tau_limit) {
            br->lo = INFINITY;
            return false;
        }
        if (gmin0 + g->p1 * t_min > 0) {
            /* the minima move along p1: rising, g never reaches 0; falling, skip to the
             * piece before the line of minima crosses 0 */
            if (g->p1 >= 0) {
                br->lo = INFINITY;
                return false;
            }
            double skip = floor((-gmin0 / g->p1 - t_min) * sn->w / two_pi);
            n += fmax(skip, 1.0);
            continue;
        }
        /* Halley starts from the sinusoid's own root with the line frozen at lo */
        double c = -(g->p0 + g->p1 * lo) / sn->R;
        double th = two_pi * n + acos(fmax(-1.0, fmin(1.0, c)));
        br->lo = lo;
        br->hi = t_min;
        br->x = fmin(fmax((th + sn->psi) / sn->w, lo), t_min);
        return true;
    }
    return false;
}

/* the root in a bracket (tau_limit cuts it: INFINITY when g is still positive there) */
static double bracket_root(const Modal* m, const GForm* g, Bracket br, double tau_limit,
                           long* evals)
{
    if (br.hi > tau_limit) {
        double v[4];
        gform_eval(m, g, tau_limit, v);
        ++*evals;
        if (v[0] > 0)
            return INFINITY;
        br.hi = tau_limit;
        br.x = fmin(br.x, br.hi);
    }
    return halley_root(m, g, br.lo, br.hi, br.x, evals);
}

MoleStatus mole_exact_segment(void* ctx, const Dynamics* d, const EventFn* ev, int nev,
                              double t0, const double y0[Y_N], double t_limit,
                              MoleTrajectory* traj, SegmentResult* res, MoleError* err)
{
    if (mole_dynamics_damped(d))
        return mole_damped_segment(ctx ? &((ExactCache*)ctx)->damped : NULL, d, ev, nev, t0,
                                   y0, t_limit, traj, res, err);
    res->damping = 0.0;
    Modal m;
    double tau_limit = t_limit - t0;
    if (!modal_init(ctx, d, y0, &m))
        return mole_error(err, MOLE_ERR_DIVERGED,
                          "the closed form is not finite at t = %.9g s: a mass or stiffness too "
                          "extreme for double precision (masses %g %g %g kg)", t0, d->mass[0],
                          d->mass[1], d->mass[2]);
    /* a phase w tau beyond 1e12 rad carries rounding of 1e-4 rad: the closed form (and any
     * engine) cannot resolve such a mode over the run, so refuse rather than guess */
    double span = mole_max(tau_limit, 0.0);
    for (int k = 0; k < m.n; k++)
        if (!m.zero[k] && !(m.omega[k] * span < 1e12))
            return mole_error(err, MOLE_ERR_DIVERGED,
                              "a mode of %.3g rad/s cannot be resolved over %.3g s in double "
                              "precision (masses %g %g %g kg)", m.omega[k], tau_limit,
                              d->mass[0], d->mass[1], d->mass[2]);
    GForm gf[MAX_EVENT_FNS];
    double next[MAX_EVENT_FNS]; /* each g is certified positive on [0, next[k]) */
    /* a sinusoid plus a line (sn[k]): its root's bracket br[k], next[k] its lower end until
     * the root itself is known */
    enum { MARCH, BRACKETED, KNOWN } how[MAX_EVENT_FNS] = {MARCH};
    Sinusoid sn[MAX_EVENT_FNS];
    Bracket br[MAX_EVENT_FNS];
    int fired = -1;
    double tau_fired = tau_limit;
    long evals = 0;
    TrigMemo memo = {.tau = NAN};
    res->extremum_count = 0;
    for (int k = 0; k < nev && fired < 0; k++) {
        gform_init(&m, &ev[k], &gf[k]);
        double v[4];
        gform_eval(&m, &gf[k], 0.0, v);
        evals++;
        next[k] = 0.0;
        if (ev[k].extremum && v[0] > v[3] && gform_sinusoid(&gf[k], &m, tau_limit, &sn[k])) {
            how[k] = sinusoid_bracket(&gf[k], &sn[k], 0.0, tau_limit, false, &br[k])
                         ? BRACKETED
                         : br[k].lo >= 0 ? KNOWN : MARCH;
            next[k] = how[k] == MARCH ? 0.0 : br[k].lo;
        }
        if (v[0] > v[3]) {
            if (how[k] == MARCH)
                next[k] = first_step(&gf[k], v);
            continue;
        }
        /* g starts at zero (the housing's velocity as it starts to slip): from here on it is
         * evaluated in the increment form, whose noise floor starts at that of a . y0 + c */
        gform_increment(d, y0, &ev[k], &gf[k]);
        gform_eval(&m, &gf[k], 0.0, v);
        if (v[0] > v[3] && !ev[k].leave_start) {
            next[k] = first_step(&gf[k], v); /* clear of zero in the finer form: marched in it */
            continue;
        }
        /* an event to leave: the longest certified start (a second derivative at its noise
         * floor would otherwise certify a few ulps and the marcher stall at the zero), also
         * when the increment form already sees g a few ulps above zero */
        double h = v[0] > v[3] ? 0.0 : step_off_zero(&m, &gf[k], v, ev[k].leave_start);
        double wmax = 0.0;
        for (int j = 0; j < m.n; j++)
            wmax = mole_max(wmax, m.omega[j]);
        if (ev[k].leave_start && !(h * wmax >= 1e-6)) /* none, or a stall-sized start */
            h = fmax(h, step_off_leave(&m, &gf[k], v));
        if (h > 0 || v[0] > v[3]) {
            next[k] = h > 0 ? h : first_step(&gf[k], v);
        } else {
            fired = k;
            tau_fired = 0.0;
        }
    }
    while (fired < 0) {
        int k = -1;
        for (int j = 0; j < nev; j++)
            if (k < 0 || next[j] < next[k])
                k = j;
        if (k < 0 || !(next[k] <= tau_limit))
            break;
        double v[4];
        if (how[k] == BRACKETED) {
            next[k] = bracket_root(&m, &gf[k], br[k], tau_limit, &evals);
            how[k] = KNOWN;
            continue;
        }
        if (how[k] == KNOWN) {
            if (ev[k].extremum && res->extremum_count < MAX_EXTREMA) {
                /* an extremum: -g rises from it to the next one */
                res->extremum_v2[res->extremum_count] = extremum_velocity(&m, &ev[k], next[k],
                                                                          res->extremum_count);
                res->extremum_count++;
                gform_negate(&gf[k]);
                sn[k].A = -sn[k].A, sn[k].B = -sn[k].B;
                sn[k].psi += sn[k].psi > 0 ? -MOLE_PI : MOLE_PI;
                if (sinusoid_bracket(&gf[k], &sn[k], next[k], tau_limit, true, &br[k]) ||
                    br[k].lo >= 0) {
                    how[k] = br[k].lo < INFINITY ? BRACKETED : KNOWN;
                    next[k] = br[k].lo;
                    continue;
                }
                /* no clean crossing: the marcher steps off this zero (or fires on it) */
                how[k] = MARCH;
                gform_eval(&m, &gf[k], next[k], v);
                evals++;
                double h = step_off_zero(&m, &gf[k], v, false);
                if (h > 0) {
                    next[k] += h;
                    continue;
                }
            }
            fired = k;
            tau_fired = next[k];
            break;
        }
        /* k is marched while it stays first in line, the one the scan above would pick:
         * before every earlier event's next, at most every later one's and tau_limit */
        double before = INFINITY, upto = tau_limit;
        for (int j = 0; j < nev; j++) {
            if (j < k)
                before = mole_min(before, next[j]);
            else if (j > k)
                upto = mole_min(upto, next[j]);
        }
        double h;
        bool root = false;
        while (!root) {
            if (++evals > MAX_EVALS)
                return mole_error(err, MOLE_ERR_DIVERGED,
                                  "the event locator did not converge near t = %.9g s",
                                  t0 + next[k]);
            gform_eval_memo(&m, &gf[k], next[k], v, &memo);
            h = v[0] <= v[3] ? 0.0 : safe_step(v[0], v[1], gf[k].L2);
            root = !(h > 4e-16 * (1.0 + next[k]));
            if (!root) {
                next[k] += h;
                if (!(next[k] < before && next[k] <= upto))
                    break; /* another event is first in line now */
            }
        }
        if (!root)
            continue;
        /* a root (or a tangency at the noise floor, as good as one) */
        if (ev[k].extremum && res->extremum_count < MAX_EXTREMA) {
            res->extremum_v2[res->extremum_count] = extremum_velocity(&m, &ev[k], next[k],
                                                                      res->extremum_count);
            res->extremum_count++;
            gform_negate(&gf[k]);
            for (int i = 0; i < 3; i++)
                v[i] = -v[i];
            h = step_off_zero(&m, &gf[k], v, false);
            if (h > 0) {
                next[k] += h;
                continue;
            }
        }
        fired = k;
        tau_fired = next[k];
    }
    res->fired = fired;
    res->t = t0 + tau_fired;
    res->steps = evals;
    modal_state(&m, tau_fired, &memo, res->y);
    if (traj) {
        double ys[Y_N];
        for (double ts = mole_traj_next_time(traj); ts < res->t && traj->count < traj->capacity;
             ts = mole_traj_next_time(traj)) {
            modal_state(&m, ts - t0, NULL, ys);
            mole_traj_push(traj, ts, ys, NULL);
        }
    }
    return MOLE_OK;
}
