/* analytic: the closed-form segment solver of a damped regime (issue 9: dashpots c0, c1).
 *
 * In one regime the active groups obey M x'' = F - K x - C v (constant F), still linear with
 * constant forcing. In the mass-weighted coordinates eta = V^T M^(1/2) x of
 * M^(-1/2) K M^(-1/2) = V diag(lambda) V^T the zero modes (a free group: every spring and
 * dashpot is internal to two bodies, so C annihilates the rigid motions K does) stay
 * uniformly accelerated, eta = P + C tau + S tau^2 / 2. A zero mode that C does damp (a
 * dashpot to the ground: a soil's Smith damping on the housing, molesim/soil.h) joins the
 * first-order system below with eigenvalue 0; its particular solution drifts at the
 * terminal speed kappa (D_zz kappa = its load), so its eta gains kappa tau. The others form the first-order
 * system w' = A w + b, w = (eta, eta'), A = [0 I; -Lambda -D], D = V^T M^(-1/2) C M^(-1/2) V,
 * which is regular (Lambda > 0): w = w_p + W exp(T tau) beta with the constant particular
 * solution w_p = (Lambda^-1 L, 0) and a real block-diagonal T from LAPACK's dgeev:
 * - a real eigenvalue r: a 1 x 1 block e^(r tau);
 * - a complex pair s +- i om: the 2 x 2 block on the eigenvector's real and imaginary parts;
 * - two eigenvalues closer than CLUSTER_REL of their size (near critical damping, where the
 *   eigenvectors become parallel and the modal form ill-conditioned, singular at exactly
 *   critical): the 2 x 2 block on their invariant subspace, the null space of
 *   A^2 - (la + lb) A + la lb (LAPACK's dgesvd; the sum and the product of a cluster are
 *   well-conditioned where each eigenvalue alone is not), T = Q^T A Q.
 * A 2 x 2 block with centre m = tr T / 2 and d = m^2 - det T has
 * exp(T tau) = e^(m tau) (C I + S (T - m I)), C = cos, cosh or 1 and S = sin(om tau) / om,
 * sinh(del tau) / del or tau for d = -om^2, del^2 or 0: one formula through critical damping.
 * An event g = a . y + c then reads
 *   g(tau) = p0 + p1 tau + p2 tau^2 + sum_b e^(m tau) (A_b C + B_b S) + sum_r G_r e^(r tau),
 * its derivatives in the same form ((A, B) -> (m A + B, d A + m B), G -> r G). The root
 * finder is exact.c's: L2 >= |g''| from e^(m t) |C| <= e^((m + del) t) and
 * e^(m t) |S| <= min(e^(m t) / om, t e^((m + del) t)); every mode decays, so a bound taken
 * at tau holds for all t >= tau (the segment's start included) and the marcher retakes it
 * where it stands; zeros at the start are stepped off with the increment form (value and
 * slope from the state) as exact.c does. */
#include "analytic_internal.h"

#include <lapacke.h>
#include <math.h>
#include <string.h>

/* as exact.c: the noise floor of g, the residue a located transition leaves
 * (analytic_internal.h), the bound */
#define NOISE_REL MOLE_NOISE_REL
#define LEAVE_REL MOLE_LEAVE_REL
#define MAX_EVALS 1000000L
/* eigenvalues closer than this (relative) form one block (near critical damping); the
 * modal form with eigenvectors loses about eps / gap: 5% keeps that at 2e-15 */
#define CLUSTER_REL 0.05
/* Gauss-Legendre panels of the dashpots' work: 8 nodes over 1 / |lambda| of the fastest mode
 * still alive; the integrand's rates are at most twice that, so the error is about
 * 1 / 16! = 5e-14 of its scale */
#define GL_NODES 8
#define GL_PANEL 1.0

/* g(tau) = p0 + p1 tau + p2 tau^2 + sum_b e^(m tau) (A C + B S) + sum G e^(r tau); index j of
 * A, B, G: the j-th derivative's coefficients (j = 0..4) */
typedef struct DForm {
    double p0, p1, p2;
    double A[6][5], B[6][5]; /* per block; dim-1 blocks use A as G */
    double L2, L3, L4;
    double scale;
    bool increment;
    double g0, g1, scale0;
} DForm;

/* e^(m tau) C(tau) and e^(m tau) S(tau) of a 2 x 2 block, without overflow */
static void block_cs(const DampedBlock* b, double tau, double* ec, double* es)
{
    if (b->d < 0) {
        double om = sqrt(-b->d), e = exp(b->m * tau), ph = om * tau;
        *ec = e * cos(ph);
        *es = e * (ph < 1e-8 ? tau : sin(ph) / om);
    } else {
        /* e^(m tau) cosh(del tau) = e^((m + del) tau) (1 + e^(-2 del tau)) / 2 */
        double del = sqrt(b->d), e = exp((b->m + del) * tau), x = 2.0 * del * tau;
        *ec = e * 0.5 * (1.0 + exp(-x));
        *es = e * (x < 1e-300 ? tau : -expm1(-x) / (2.0 * del));
    }
}

/* ec - 1 - m tau and es - tau, for the increment form (small tau without cancellation) */
static void block_cs_inc(const DampedBlock* b, double tau, double* ecr, double* esr)
{
    double rate = fabs(b->m) + sqrt(fabs(b->d));
    if (rate * tau > 0.5) {
        double ec, es;
        block_cs(b, tau, &ec, &es);
        *ecr = ec - 1.0 - b->m * tau;
        *esr = es - tau;
        return;
    }
    double mt = b->m * tau, em1 = expm1(mt), cm1, sm;
    double x = sqrt(fabs(b->d)) * tau;
    if (b->d < 0) {
        double sh = sin(0.5 * x);
        cm1 = -2.0 * sh * sh;                              /* cos - 1 */
        sm = x < 1e-8 ? 0.0 : (sin(x) - x) / sqrt(-b->d); /* S - tau */
    } else {
        double sh = sinh(0.5 * x);
        cm1 = 2.0 * sh * sh;
        sm = x < 1e-8 ? 0.0 : (sinh(x) - x) / sqrt(b->d);
    }
    /* e^(mt) C - 1 - mt = (em1 - mt) + em1 cm1 + cm1; e^(mt) S - tau = e^(mt) sm + em1 tau */
    *ecr = (em1 - mt) + em1 * cm1 + cm1;
    *esr = (1.0 + em1) * sm + em1 * tau;
}

/* exact.c's reduction to groups: the active bodies that carry a group, their masses,
 * stiffness and damping (a group's: the sum over its members' rows and columns) */
static void reduce(const Dynamics* d, DampedModal* m, double mass[3], double Kr[3][3],
                   double Cr[3][3])
{
    m->n = 0;
    for (int i = 0; i < 3; i++) {
        m->rep[i] = mole_dyn_rep(d, i);
        m->act[i] = d->active[m->rep[i]];
        if (m->act[i] && m->rep[i] == i) {
            m->idx[i] = m->n;
            m->dof[m->n++] = i;
        }
    }
    for (int i = 0; i < 3; i++)
        m->idx[i] = m->idx[m->rep[i]];
    for (int i = 0; i < m->n; i++) {
        int bi = m->dof[i];
        mass[i] = 0.0;
        for (int b = 0; b < 3; b++)
            if (m->act[b] && m->rep[b] == bi)
                mass[i] += d->mass[b];
        for (int j = 0; j < m->n; j++) {
            Kr[i][j] = Cr[i][j] = 0.0;
            for (int b = 0; b < 3; b++)
                for (int c = 0; c < 3; c++)
                    if (m->act[b] && m->act[c] && m->rep[b] == bi && m->rep[c] == m->dof[j]) {
                        Kr[i][j] += d->K[b][c];
                        Cr[i][j] += d->C[b][c];
                    }
        }
    }
}

/* the invariant subspace of a cluster (sum s, product p of its two eigenvalues): the null
 * space of A^2 - s A + p I. false when it is not clearly two-dimensional */
static bool cluster_basis(int N, const double A[6][6], double s, double p, double Q[6][2])
{
    double M2[36], sv[6], U[36], VT[36], superb[6];
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            double a2 = 0.0;
            for (int k = 0; k < N; k++)
                a2 += A[i][k] * A[k][j];
            M2[i * N + j] = a2 - s * A[i][j] + (i == j ? p : 0.0);
        }
    if (LAPACKE_dgesvd(LAPACK_ROW_MAJOR, 'N', 'A', N, N, M2, N, sv, U, N, VT, N, superb) != 0)
        return false;
    /* the two smallest singular values against the third: a separated cluster */
    if (N > 2 && !(sv[N - 2] < 1e-6 * sv[N - 3]))
        return false;
    for (int i = 0; i < N; i++) {
        Q[i][0] = VT[(N - 2) * N + i];
        Q[i][1] = VT[(N - 1) * N + i];
    }
    return true;
}

/* the decomposition of d's regime (masses, K, C, ties: not F, not the start); false when it
 * is not finite or the basis W is numerically singular */
static bool dmodal_basis(const Dynamics* d, DampedModal* m)
{
    memset(m, 0, sizeof *m);
    double mass[3], Kr[3][3], Cr[3][3];
    reduce(d, m, mass, Kr, Cr);
    int n = m->n;
    double Kt[3][3] = {{0}};
    for (int i = 0; i < n; i++)
        m->sq[i] = sqrt(mass[i]);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            Kt[i][j] = Kr[i][j] / (m->sq[i] * m->sq[j]);
    mole_sym_eigen(n, (const double(*)[3])Kt, m->lambda, m->V);
    double lmax = 0.0, kmax = 0.0, mmin = INFINITY;
    for (int k = 0; k < n; k++)
        lmax = fmax(lmax, fabs(m->lambda[k]));
    for (int b = 0; b < 3; b++) {
        mmin = fmin(mmin, d->mass[b]);
        for (int c = 0; c < 3; c++)
            kmax = fmax(kmax, fabs(d->K[b][c]));
    }
    lmax = fmax(lmax, kmax / mmin); /* the scale, also when all modes are rigid */
    for (int k = 0; k < n; k++) {
        for (int i = 0; i < n; i++)
            m->T[i][k] = m->V[i][k] / m->sq[i];
        m->zero[k] = !(m->lambda[k] > 1e-10 * lmax);
        if (!m->zero[k])
            m->mode[m->nm++] = k;
    }
    /* a rigid mode that C damps (its modal damping above the rounding of a C that only joins
     * bodies) drifts at a terminal speed instead of accelerating: it joins the system */
    double Dall[3][3], dmax = 0.0;
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
            double s = 0.0;
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++)
                    s += m->V[i][a] * Cr[i][j] / (m->sq[i] * m->sq[j]) * m->V[j][b];
            Dall[a][b] = s;
            dmax = fmax(dmax, fabs(s));
        }
    for (int k = 0; k < n; k++) {
        if (!m->zero[k])
            continue;
        double row = 0.0;
        for (int b = 0; b < n; b++)
            row = fmax(row, fabs(Dall[k][b]));
        if (row > 1e-9 * dmax && Dall[k][k] > 1e-9 * dmax) {
            m->zero[k] = false;
            m->drift[m->nm] = true;
            m->mode[m->nm++] = k;
        }
    }
    /* the modal damping D = V^T M^(-1/2) C M^(-1/2) V on the non-zero modes */
    double D[3][3];
    for (int a = 0; a < m->nm; a++)
        for (int b = 0; b < m->nm; b++) {
            double s = 0.0;
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++)
                    s += m->V[i][m->mode[a]] * Cr[i][j] / (m->sq[i] * m->sq[j]) *
                         m->V[j][m->mode[b]];
            D[a][b] = m->D[a][b] = s;
        }
    int nm = m->nm, N = 2 * nm;
    double A[6][6] = {{0}};
    for (int a = 0; a < nm; a++) {
        A[a][nm + a] = 1.0;
        A[nm + a][a] = m->drift[a] ? 0.0 : -m->lambda[m->mode[a]];
        for (int b = 0; b < nm; b++)
            A[nm + a][nm + b] = -D[a][b];
    }
    bool finite = true;
    for (int k = 0; k < n; k++)
        for (int i = 0; i < n; i++)
            finite = finite && isfinite(m->T[i][k]);
    if (N == 0 || !finite)
        return finite;
    double Ac[36], wr[6], wi[6], VR[36];
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++)
            Ac[i * N + j] = A[i][j];
    if (LAPACKE_dgeev(LAPACK_ROW_MAJOR, 'N', 'V', N, Ac, N, wr, wi, NULL, 1, VR, N) != 0)
        return false;
    bool used[6] = {false};
    int col = 0;
    m->rho = 0.0;
    for (int j = 0; j < N; j++)
        m->rho = fmax(m->rho, hypot(wr[j], wi[j]));
    for (int j = 0; j < N; j++) {
        if (used[j])
            continue;
        DampedBlock* b = &m->blk[m->nb++];
        b->col = col;
        double lam = hypot(wr[j], wi[j]);
        /* a partner closer than CLUSTER_REL: the conjugate of a nearly real pair, or a
         * nearly equal real eigenvalue */
        int partner = -1;
        if (wi[j] != 0.0 && fabs(wi[j]) < CLUSTER_REL * lam) {
            partner = j + 1;
        } else if (wi[j] == 0.0) {
            for (int k = j + 1; k < N && partner < 0; k++)
                if (!used[k] && wi[k] == 0.0 &&
                    fabs(wr[k] - wr[j]) < CLUSTER_REL * fmax(fabs(wr[k]), fabs(wr[j])))
                    partner = k;
        }
        if (partner >= 0) {
            /* the cluster's sum and product (a pair: 2 s and s^2 + om^2) */
            double s = wr[j] + wr[partner],
                   p = wi[j] != 0.0 ? wr[j] * wr[j] + wi[j] * wi[j] : wr[j] * wr[partner];
            double Q[6][2];
            if (!cluster_basis(N, (const double(*)[6])A, s, p, Q))
                return false;
            for (int i = 0; i < N; i++)
                m->W[i][col] = Q[i][0], m->W[i][col + 1] = Q[i][1];
            for (int r = 0; r < 2; r++)
                for (int c = 0; c < 2; c++) {
                    double t = 0.0;
                    for (int i = 0; i < N; i++)
                        for (int k = 0; k < N; k++)
                            t += Q[i][r] * A[i][k] * Q[k][c];
                    b->T[r][c] = t;
                }
            used[j] = used[partner] = true;
            b->dim = 2;
            col += 2;
        } else if (wi[j] != 0.0) {
            /* v = p + i q for s + i om: A p = s p - om q, A q = om p + s q */
            for (int i = 0; i < N; i++)
                m->W[i][col] = VR[i * N + j], m->W[i][col + 1] = VR[i * N + j + 1];
            b->T[0][0] = b->T[1][1] = wr[j];
            b->T[0][1] = wi[j];
            b->T[1][0] = -wi[j];
            used[j] = used[j + 1] = true;
            b->dim = 2;
            col += 2;
        } else {
            for (int i = 0; i < N; i++)
                m->W[i][col] = VR[i * N + j];
            b->r = wr[j];
            used[j] = true;
            b->dim = 1;
            col += 1;
        }
        if (b->dim == 2) {
            b->m = 0.5 * (b->T[0][0] + b->T[1][1]);
            double det = b->T[0][0] * b->T[1][1] - b->T[0][1] * b->T[1][0];
            b->d = b->m * b->m - det;
        }
    }
    /* W's LU factors, refused when W is numerically singular */
    double anorm = 0.0, rcond;
    lapack_int ipiv[6];
    for (int i = 0; i < N; i++) {
        double row = 0.0;
        for (int j = 0; j < N; j++) {
            m->LU[i * N + j] = m->W[i][j];
            row += fabs(m->W[i][j]);
        }
        anorm = fmax(anorm, row);
    }
    if (LAPACKE_dgetrf(LAPACK_ROW_MAJOR, N, N, m->LU, N, ipiv) != 0)
        return false;
    if (LAPACKE_dgecon(LAPACK_ROW_MAJOR, 'I', N, m->LU, N, anorm, &rcond) != 0 ||
        !(rcond > 1e-12))
        return false;
    for (int i = 0; i < N; i++)
        m->ipiv[i] = (int)ipiv[i];
    return isfinite(m->rho);
}

/* the start: the loads (the forcing, the held bodies' springs, the tied bodies' offsets),
 * the zero modes' motion, the particular solution and the coefficients beta = W^-1 (w0 -
 * w_p); false when they are not finite */
static bool dmodal_start(const Dynamics* d, const double y0[Y_N], double tau_lim,
                         DampedModal* m)
{
    memcpy(m->y0, y0, sizeof m->y0);
    m->tau_lim = fmax(tau_lim, 0.0);
    for (int i = 0; i < 3; i++)
        m->off[i] = y0[i] - y0[m->rep[i]];
    int n = m->n, nm = m->nm, N = 2 * nm;
    double Fe[3];
    for (int i = 0; i < n; i++) {
        Fe[i] = 0.0;
        for (int b = 0; b < 3; b++) {
            if (!m->act[b] || m->rep[b] != m->dof[i])
                continue;
            /* inactive bodies: v = 0, x fixed; tied bodies: the carrier's v, an offset */
            double fb = d->F[b];
            for (int j = 0; j < 3; j++) {
                if (!m->act[j])
                    fb -= d->K[b][j] * y0[j];
                else if (m->rep[j] != j)
                    fb -= d->K[b][j] * m->off[j];
            }
            Fe[i] += fb;
        }
    }
    double eta[3], deta[3], load[3];
    for (int k = 0; k < n; k++) {
        eta[k] = deta[k] = load[k] = 0.0;
        for (int i = 0; i < n; i++) {
            int bi = m->dof[i];
            eta[k] += m->V[i][k] * m->sq[i] * y0[bi];
            deta[k] += m->V[i][k] * m->sq[i] * y0[3 + bi];
            load[k] += m->V[i][k] * Fe[i] / m->sq[i];
        }
        if (m->zero[k]) {
            m->P[k] = eta[k];
            m->C[k] = deta[k];
            m->S[k] = load[k];
        }
    }
    /* the drifting modes' terminal speeds: D_zz kappa = L_z (the other modes at rest in
     * the particular solution), then the oscillating modes' offsets with that drift */
    double kappa[3] = {0, 0, 0};
    int zi[3], nz = 0;
    for (int a = 0; a < nm; a++)
        if (m->drift[a])
            zi[nz++] = a;
    if (nz > 0) {
        double Mz[3][4];
        for (int r = 0; r < nz; r++) {
            for (int c = 0; c < nz; c++)
                Mz[r][c] = m->D[zi[r]][zi[c]];
            Mz[r][nz] = load[m->mode[zi[r]]];
        }
        for (int c = 0; c < nz; c++) { /* Gauss-Jordan, partial pivoting (nz <= 3) */
            int piv = c;
            for (int r = c + 1; r < nz; r++)
                if (fabs(Mz[r][c]) > fabs(Mz[piv][c]))
                    piv = r;
            for (int j = 0; j <= nz; j++) {
                double t = Mz[c][j];
                Mz[c][j] = Mz[piv][j], Mz[piv][j] = t;
            }
            if (!(fabs(Mz[c][c]) > 0))
                return false;
            for (int r = 0; r < nz; r++) {
                if (r == c)
                    continue;
                double f = Mz[r][c] / Mz[c][c];
                for (int j = c; j <= nz; j++)
                    Mz[r][j] -= f * Mz[c][j];
            }
        }
        for (int r = 0; r < nz; r++)
            kappa[zi[r]] = Mz[r][nz] / Mz[r][r];
    }
    double rhs[6];
    for (int a = 0; a < nm; a++) {
        int k = m->mode[a];
        if (m->drift[a]) {
            m->wp[a] = 0.0;
            m->wp[nm + a] = kappa[a];
        } else {
            double push = load[k];
            for (int z = 0; z < nz; z++)
                push -= m->D[a][zi[z]] * kappa[zi[z]];
            m->wp[a] = push / m->lambda[k];
            m->wp[nm + a] = 0.0;
        }
        rhs[a] = eta[k] - m->wp[a];
        rhs[nm + a] = nz > 0 ? deta[k] - m->wp[nm + a] : deta[k];
    }
    lapack_int ipiv[6];
    for (int i = 0; i < N; i++)
        ipiv[i] = (lapack_int)m->ipiv[i];
    if (N > 0 && LAPACKE_dgetrs(LAPACK_ROW_MAJOR, 'N', N, 1, m->LU, N, ipiv, rhs, 1) != 0)
        return false;
    bool finite = true;
    for (int i = 0; i < N; i++) {
        m->beta[i] = rhs[i];
        finite = finite && isfinite(rhs[i]) && isfinite(m->wp[i]);
    }
    for (int k = 0; k < n; k++)
        finite = finite && isfinite(m->P[k]) && isfinite(m->C[k]) && isfinite(m->S[k]);
    return finite;
}

/* the cache's key of d: what the decomposition depends on */
static void cache_key(const Dynamics* d, double key[21], int ties[6])
{
    memcpy(key, d->mass, sizeof d->mass);
    memcpy(key + 3, d->K, sizeof d->K);
    memcpy(key + 12, d->C, sizeof d->C);
    for (int i = 0; i < 3; i++) {
        ties[i] = d->active[i];
        ties[3 + i] = d->follow[i];
    }
}

/* the closed form of d's regime from y0: the decomposition from the cache when d's regime
 * was decomposed recently (cache may be NULL) */
static bool dmodal_init(DampedCache* cache, const Dynamics* d, const double y0[Y_N],
                        double tau_lim, DampedModal* m)
{
    double key[21];
    int ties[6];
    cache_key(d, key, ties);
    int hit = -1;
    for (int e = 0; cache && e < MOLE_DAMPED_CACHE && hit < 0; e++)
        if (cache->valid[e] && memcmp(cache->key[e], key, sizeof key) == 0 &&
            memcmp(cache->key_ties[e], ties, sizeof ties) == 0)
            hit = e;
    if (hit >= 0) {
        *m = cache->modal[hit];
    } else {
        if (!dmodal_basis(d, m))
            return false;
        if (cache) {
            int e = cache->next;
            cache->next = (e + 1) % MOLE_DAMPED_CACHE;
            cache->valid[e] = true;
            memcpy(cache->key[e], key, sizeof key);
            memcpy(cache->key_ties[e], ties, sizeof ties);
            cache->modal[e] = *m;
        }
    }
    return dmodal_start(d, y0, tau_lim, m);
}

/* w(tau) - w_p: sum_b W_b exp(T_b tau) beta_b */
static void dmodal_w(const DampedModal* m, double tau, double w[6])
{
    int N = 2 * m->nm;
    for (int i = 0; i < N; i++)
        w[i] = 0.0;
    for (int k = 0; k < m->nb; k++) {
        const DampedBlock* b = &m->blk[k];
        double e[2];
        if (b->dim == 1) {
            e[0] = exp(b->r * tau) * m->beta[b->col];
        } else {
            double ec, es, b0 = m->beta[b->col], b1 = m->beta[b->col + 1];
            block_cs(b, tau, &ec, &es);
            /* e^(m tau) (C beta + S (T - m I) beta) */
            e[0] = ec * b0 + es * ((b->T[0][0] - b->m) * b0 + b->T[0][1] * b1);
            e[1] = ec * b1 + es * (b->T[1][0] * b0 + (b->T[1][1] - b->m) * b1);
        }
        for (int c = 0; c < b->dim; c++)
            for (int i = 0; i < N; i++)
                w[i] += m->W[i][b->col + c] * e[c];
    }
}

static void dmodal_state(const DampedModal* m, double tau, double y[Y_N])
{
    double w[6], eta[3], deta[3];
    dmodal_w(m, tau, w);
    for (int k = 0; k < m->n; k++)
        if (m->zero[k]) {
            eta[k] = m->P[k] + m->C[k] * tau + 0.5 * m->S[k] * tau * tau;
            deta[k] = m->C[k] + m->S[k] * tau;
        }
    for (int a = 0; a < m->nm; a++) {
        eta[m->mode[a]] = m->wp[a] + w[a];
        deta[m->mode[a]] = w[m->nm + a];
        if (m->drift[a]) { /* the terminal drift */
            eta[m->mode[a]] += m->wp[m->nm + a] * tau;
            deta[m->mode[a]] += m->wp[m->nm + a];
        }
    }
    memcpy(y, m->y0, sizeof(double) * Y_N);
    for (int i = 0; i < m->n; i++) {
        double x = 0, v = 0;
        for (int k = 0; k < m->n; k++) {
            x += m->T[i][k] * eta[k];
            v += m->T[i][k] * deta[k];
        }
        y[m->dof[i]] = x;
        y[3 + m->dof[i]] = v;
    }
    for (int b = 0; b < 3; b++)
        if (m->act[b] && m->rep[b] != b) {
            y[b] = y[m->rep[b]] + m->off[b];
            y[3 + b] = y[3 + m->rep[b]];
        }
}

/* the decay factors of block_bound: sup e^(lead t), sup e^(m t) |S|, and om (0 unless
 * oscillating) */
static void block_decay(const DampedBlock* b, double tau, double tau_lim, double* e, double* s,
                        double* om)
{
    *om = 0.0;
    if (b->dim == 1) {
        *e = exp((b->r <= 0 ? tau : tau_lim) * b->r);
        *s = 0.0;
        return;
    }
    double del = b->d > 0 ? sqrt(b->d) : 0.0, lead = b->m + del;
    *e = exp((lead <= 0 ? tau : tau_lim) * lead);
    /* e^(m t) |S| <= t e^(lead t); for lead = -alpha < 0 its sup over t >= tau is
     * tau e^(-alpha tau) past the peak at 1 / alpha, 1 / (e alpha) before it */
    if (lead < 0)
        *s = tau * -lead >= 1.0 ? tau * *e : 1.0 / (2.718281828459045 * -lead);
    else
        *s = tau_lim * *e;
    if (b->d < 0)
        *om = sqrt(-b->d);
}

/* the bound of block_bound from the decay factors */
static double bound_with(double A, double B, double e, double s, double om)
{
    double lin = fabs(A) * e + fabs(B) * s;
    if (om > 0) { /* |A cos + B sin / om| <= sqrt(A^2 + (B / om)^2) */
        double Bo = B / om;
        lin = fmin(lin, sqrt(A * A + Bo * Bo) * e);
    }
    return lin;
}

/* sup over t in [tau, tau_lim] of |e^(m t) (A C + B S)| (|G e^(r t)| for dim 1): every
 * mode decays, so the bound at the marcher's position holds for the rest of the segment and
 * shrinks with the modes (a g creeping up to its root on a decayed mode is not stepped at
 * the pace of the start's curvature). A mode at rounding level above zero growth (an
 * undamped mode's real part) is bounded by its growth up to tau_lim. */
static double block_bound(const DampedBlock* b, double A, double B, double tau, double tau_lim)
{
    double e, s, om;
    block_decay(b, tau, tau_lim, &e, &s, &om);
    return bound_with(A, B, e, s, om);
}

/* bounds on the second, third and fourth derivatives of g over [tau, tau_lim] */
static void dform_bounds(const DampedModal* m, const DForm* g, double tau, double L[3])
{
    L[0] = 2.0 * fabs(g->p2), L[1] = L[2] = 0.0;
    for (int k = 0; k < m->nb; k++) {
        double e, s, om;
        block_decay(&m->blk[k], tau, m->tau_lim, &e, &s, &om);
        for (int j = 0; j < 3; j++)
            L[j] += bound_with(g->A[k][2 + j], g->B[k][2 + j], e, s, om);
    }
}

static void dform_init(const DampedModal* m, const EventFn* ev, DForm* g)
{
    memset(g, 0, sizeof *g);
    g->p0 = ev->c;
    g->scale = fabs(ev->c);
    for (int j = 0; j < Y_N; j++) {
        if (!m->act[j % 3]) {
            g->p0 += ev->a[j] * m->y0[j];
            g->scale += fabs(ev->a[j] * m->y0[j]);
        } else if (j < 3 && m->rep[j] != j) {
            g->p0 += ev->a[j] * m->off[j];
            g->scale += fabs(ev->a[j] * m->off[j]);
        }
    }
    /* g's weights on each mode's eta (al) and eta' (be) */
    double al[3], be[3];
    for (int k = 0; k < m->n; k++) {
        al[k] = be[k] = 0.0;
        for (int i = 0; i < m->n; i++) {
            al[k] += ev->a[m->dof[i]] * m->T[i][k];
            be[k] += ev->a[3 + m->dof[i]] * m->T[i][k];
        }
        for (int b = 0; b < 3; b++)
            if (m->act[b] && m->rep[b] != b) {
                al[k] += ev->a[b] * m->T[m->idx[b]][k];
                be[k] += ev->a[3 + b] * m->T[m->idx[b]][k];
            }
        if (m->zero[k]) {
            g->p0 += al[k] * m->P[k] + be[k] * m->C[k];
            g->p1 += al[k] * m->C[k] + be[k] * m->S[k];
            g->p2 += 0.5 * al[k] * m->S[k];
            g->scale += fabs(al[k] * m->P[k]) + fabs(be[k] * m->C[k]);
        }
    }
    int nm = m->nm;
    double h[6];
    for (int a = 0; a < nm; a++) {
        h[a] = al[m->mode[a]];
        h[nm + a] = be[m->mode[a]];
        g->p0 += h[a] * m->wp[a];
        g->scale += fabs(h[a] * m->wp[a]);
        if (m->drift[a]) { /* the drift: kappa tau in eta, kappa in eta' */
            double kap = m->wp[nm + a];
            g->p0 += h[nm + a] * kap;
            g->p1 += h[a] * kap;
            g->scale += fabs(h[nm + a] * kap);
        }
    }
    for (int k = 0; k < m->nb; k++) {
        const DampedBlock* b = &m->blk[k];
        double u[2] = {0, 0};
        for (int c = 0; c < b->dim; c++)
            for (int i = 0; i < 2 * nm; i++)
                u[c] += h[i] * m->W[i][b->col + c];
        double A, B = 0.0;
        if (b->dim == 1) {
            A = u[0] * m->beta[b->col];
        } else {
            double b0 = m->beta[b->col], b1 = m->beta[b->col + 1];
            A = u[0] * b0 + u[1] * b1;
            B = u[0] * ((b->T[0][0] - b->m) * b0 + b->T[0][1] * b1) +
                u[1] * (b->T[1][0] * b0 + (b->T[1][1] - b->m) * b1);
        }
        for (int j = 0; j < 5; j++) {
            g->A[k][j] = A, g->B[k][j] = B;
            double An = b->dim == 1 ? b->r * A : b->m * A + B, Bn = b->d * A + b->m * B;
            A = An, B = b->dim == 1 ? 0.0 : Bn;
        }
        g->scale += block_bound(b, g->A[k][0], g->B[k][0], 0.0, m->tau_lim);
    }
    double L[3];
    dform_bounds(m, g, 0.0, L);
    g->L2 = L[0], g->L3 = L[1], g->L4 = L[2];
}

static void dform_increment(const Dynamics* d, const double y0[Y_N], const EventFn* ev,
                            DForm* g)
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

/* g, g', g'' at tau and the noise floor there */
static void dform_eval(const DampedModal* m, const DForm* g, double tau, double out[4])
{
    double v = g->p0 + (g->p1 + g->p2 * tau) * tau, d1 = g->p1 + 2.0 * g->p2 * tau,
           d2 = 2.0 * g->p2;
    double inc = g->g0 + (g->g1 + g->p2 * tau) * tau, dinc = g->g1 + 2.0 * g->p2 * tau;
    double inc_scale = g->scale0;
    for (int k = 0; k < m->nb; k++) {
        const DampedBlock* b = &m->blk[k];
        const double *A = g->A[k], *B = g->B[k];
        double ec, es, ecr = 0.0, esr = 0.0;
        if (b->dim == 1) {
            ec = exp(b->r * tau), es = 0.0;
            if (g->increment)
                ecr = fabs(b->r * tau) > 0.5 ? ec - 1.0 - b->r * tau
                                             : expm1(b->r * tau) - b->r * tau;
        } else {
            block_cs(b, tau, &ec, &es);
            if (g->increment)
                block_cs_inc(b, tau, &ecr, &esr);
        }
        v += A[0] * ec + B[0] * es;
        d1 += A[1] * ec + B[1] * es;
        d2 += A[2] * ec + B[2] * es;
        if (g->increment) {
            /* d/dtau of A (ec - 1 - m tau) + B (es - tau) = A1 (ec - 1) + B1 es */
            double ecm1 = ecr + (b->dim == 1 ? b->r : b->m) * tau;
            inc += A[0] * ecr + B[0] * esr;
            dinc += A[1] * ecm1 + B[1] * es;
            double rate = b->dim == 1 ? fabs(b->r) : fabs(b->m) + sqrt(fabs(b->d));
            inc_scale += fmin(rate * tau, 2.0) * block_bound(b, A[0], B[0], 0.0, m->tau_lim);
        }
    }
    double tail = fabs(g->p1 * tau) + fabs(g->p2) * tau * tau;
    out[0] = g->increment ? inc : v;
    out[1] = g->increment ? dinc : d1;
    out[2] = d2;
    out[3] = NOISE_REL * ((g->increment ? inc_scale : g->scale) + tail);
}

static double dform_noise(const DampedModal* m, const DForm* g, double tau)
{
    double sc = g->scale;
    if (g->increment) {
        sc = g->scale0;
        for (int k = 0; k < m->nb; k++) {
            const DampedBlock* b = &m->blk[k];
            double rate = b->dim == 1 ? fabs(b->r) : fabs(b->m) + sqrt(fabs(b->d));
            sc += fmin(rate * tau, 2.0) * block_bound(b, g->A[k][0], g->B[k][0], 0.0, m->tau_lim);
        }
    }
    return NOISE_REL * (sc + fabs(g->p1 * tau) + fabs(g->p2) * tau * tau);
}

static double dform_noise_fn(const void* m, const void* g, double tau)
{
    return dform_noise((const DampedModal*)m, (const DForm*)g, tau);
}

/* exact.c's step_off_zero on the damped form (the shared marcher, analytic_internal.h) */
static double step_off_zero(const DampedModal* m, const DForm* g, const double v[4], bool leave)
{
    MoleMarchForm f = {g->p1, g->L2, g->L3, g->scale, dform_noise_fn, m, g};
    return mole_march_step_off_zero(&f, v, leave);
}

/* g''' at tau = 0 */
static double dform_d3(const DampedModal* m, const DForm* g)
{
    double d3 = 0.0;
    for (int k = 0; k < m->nb; k++)
        d3 += g->A[k][3];
    return d3;
}

/* exact.c's step_off_leave on the damped form, going on to the next order where one
 * order's bound certifies nothing (exact.c returns there) */
static double step_off_leave(const DampedModal* m, const DForm* g, const double v[4])
{
    double D[4] = {v[0], v[1], v[2], dform_d3(m, g)};
    double noise[4] = {v[3], NOISE_REL * (fabs(g->p1) + sqrt(g->L2 * g->scale)),
                       NOISE_REL * g->L2, NOISE_REL * g->L3};
    double L[5] = {0, 0, g->L2, g->L3, g->L4};
    for (int n = 1; n <= 3; n++) {
        if (!(D[n] > noise[n])) {
            if (D[n] < -noise[n] * (LEAVE_REL / NOISE_REL))
                return 0.0;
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
            if (lb > fmax(v[3], dform_noise(m, g, h)))
                return h;
        }
        /* a rise too slow for this order's bound (a curvature of 1e-6 m/s^2 beside a third
         * derivative of 0.1: a hammer whose force spring and dashpot nearly cancel) may be
         * certified by the next order's, with this one's positive term kept */
    }
    return 0.0;
}

static void dform_negate(DForm* g)
{
    g->p0 = -g->p0, g->p1 = -g->p1, g->p2 = -g->p2;
    for (int k = 0; k < 6; k++)
        for (int j = 0; j < 5; j++)
            g->A[k][j] = -g->A[k][j], g->B[k][j] = -g->B[k][j];
}

/* the fastest rate of the blocks still above 1e-17 of the largest at t: a block decayed below
 * that adds nothing the quadrature could see (a stiff dashpot's fast mode is gone within
 * microseconds, after which panels follow the slow one) */
static double rate_alive(const DampedModal* m, double t)
{
    double amp[6], top = 0.0, rate = 0.0;
    for (int k = 0; k < m->nb; k++) {
        const DampedBlock* b = &m->blk[k];
        double lead = b->dim == 1 ? b->r : b->m + (b->d > 0 ? sqrt(b->d) : 0.0);
        double a = fabs(m->beta[b->col]) + (b->dim == 2 ? fabs(m->beta[b->col + 1]) : 0.0);
        amp[k] = a * exp(fmin(lead, 0.0) * t);
        top = fmax(top, amp[k]);
    }
    for (int k = 0; k < m->nb; k++) {
        const DampedBlock* b = &m->blk[k];
        if (amp[k] >= 1e-17 * top)
            rate = fmax(rate, b->dim == 1 ? fabs(b->r) : fabs(b->m) + sqrt(fabs(b->d)));
    }
    return rate;
}

/* the dashpots' work over [0, tau]: the integral of v^T C v on the closed form, by
 * Gauss-Legendre panels (GL_NODES nodes, GL_PANEL over the fastest rate still alive). In
 * modal coordinates v^T C v = eta'^T D eta' over the system's modes (C annihilates the other
 * rigid ones) */
static double dashpot_work(const DampedModal* m, double tau)
{
    static const double x8[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                 0.9602898564975363};
    static const double w8[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                 0.1012285362903763};
    double work = 0.0;
    for (double t0 = 0.0; t0 < tau;) {
        double rate = rate_alive(m, t0);
        /* every block decayed: the power is constant (the drift's terminal speed, or 0) */
        double h = rate > 0 ? fmin(GL_PANEL / rate, tau - t0) : tau - t0;
        double mid = t0 + 0.5 * h, sum = 0.0;
        for (int q = 0; q < GL_NODES; q++) {
            double t = mid + (q < 4 ? -1.0 : 1.0) * x8[q % 4] * 0.5 * h, w[6], pw = 0.0;
            dmodal_w(m, t, w);
            for (int a = 0; a < m->nm; a++)
                w[m->nm + a] += m->wp[m->nm + a]; /* the drift's speed (0 otherwise) */
            for (int a = 0; a < m->nm; a++)
                for (int b = 0; b < m->nm; b++)
                    pw += w[m->nm + a] * m->D[a][b] * w[m->nm + b];
            sum += w8[q % 4] * pw;
        }
        work += 0.5 * h * sum;
        t0 = h < tau - t0 ? t0 + h : tau;
    }
    return work;
}

MoleStatus mole_damped_segment(DampedCache* cache, const Dynamics* d, const EventFn* ev,
                               int nev, double t0, const double y0[Y_N], double t_limit,
                               MoleTrajectory* traj, SegmentResult* res, MoleError* err)
{
    DampedModal m;
    double tau_limit = t_limit - t0;
    if (!dmodal_init(cache, d, y0, tau_limit, &m))
        return mole_error(err, MOLE_ERR_DIVERGED,
                          "the damped closed form is not finite or its modal basis is "
                          "singular at t = %.9g s (masses %g %g %g kg)", t0, d->mass[0],
                          d->mass[1], d->mass[2]);
    if (!(m.rho * fmax(tau_limit, 0.0) < 1e12))
        return mole_error(err, MOLE_ERR_DIVERGED,
                          "a mode of %.3g 1/s cannot be resolved over %.3g s in double "
                          "precision (masses %g %g %g kg)", m.rho, tau_limit, d->mass[0],
                          d->mass[1], d->mass[2]);
    DForm gf[MAX_EVENT_FNS];
    double next[MAX_EVENT_FNS], bound_at[MAX_EVENT_FNS] = {0};
    int fired = -1;
    double tau_fired = tau_limit;
    long evals = 0;
    res->extremum_count = 0;
    for (int k = 0; k < nev && fired < 0; k++) {
        dform_init(&m, &ev[k], &gf[k]);
        double v[4];
        dform_eval(&m, &gf[k], 0.0, v);
        evals++;
        next[k] = 0.0;
        if (v[0] > v[3])
            continue;
        dform_increment(d, y0, &ev[k], &gf[k]);
        dform_eval(&m, &gf[k], 0.0, v);
        if (v[0] > v[3] && !ev[k].leave_start)
            continue;
        double h = v[0] > v[3] ? 0.0 : step_off_zero(&m, &gf[k], v, ev[k].leave_start);
        if (ev[k].leave_start && !(h * m.rho >= 1e-6))
            h = fmax(h, step_off_leave(&m, &gf[k], v));
        if (h > 0 || v[0] > v[3]) {
            next[k] = h;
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
        if (++evals > MAX_EVALS)
            return mole_error(err, MOLE_ERR_DIVERGED,
                              "the event locator did not converge near t = %.9g s", t0 + next[k]);
        double v[4];
        dform_eval(&m, &gf[k], next[k], v);
        /* a bound taken at bound_at holds from there on: retaken after half a 1 / rho */
        if (next[k] - bound_at[k] > 0.5 / m.rho) {
            double L[3];
            dform_bounds(&m, &gf[k], next[k], L);
            gf[k].L2 = L[0];
            bound_at[k] = next[k];
        }
        double h = v[0] <= v[3] ? 0.0 : mole_march_safe_step(v[0], v[1], gf[k].L2);
        if (h > 4e-16 * (1.0 + next[k])) {
            next[k] += h;
            continue;
        }
        if (ev[k].extremum && res->extremum_count < MAX_EXTREMA) {
            double ye[Y_N];
            dmodal_state(&m, next[k], ye);
            res->extremum_v2[res->extremum_count++] = ye[Y_V2];
            dform_negate(&gf[k]);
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
    dmodal_state(&m, tau_fired, res->y);
    res->damping = dashpot_work(&m, tau_fired);
    if (traj) {
        double ys[Y_N];
        for (double ts = mole_traj_next_time(traj); ts < res->t && traj->count < traj->capacity;
             ts = mole_traj_next_time(traj)) {
            dmodal_state(&m, ts - t0, ys);
            mole_traj_push(traj, ts, ys, NULL);
        }
    }
    return MOLE_OK;
}
