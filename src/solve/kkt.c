/* Closed kinematic loops (DESIGN Sec. 9): the constraints Φ(q) = 0 of the loops cut
 * open into the tree, evaluated with the generic kinematics (src/mech/constraints_tpl.h)
 * in double, dual and hyper-dual numbers; their rank-revealing factorization; the
 * assembly from the joints' initial values; the linearization on the independent
 * directions.
 *
 * With N an orthonormal basis of null(Φ_q) (the right singular vectors of the zero
 * singular values), δq = N δz and
 *     M̂ = Nᵀ M N,   Ĉ = Nᵀ C N,   K̂ = Nᵀ H N,   H = ∂F/∂q + Σ_k μ_k ∂²Φ_k/∂q²,
 * where μ, the constraint forces, solve Φ_qᵀ μ = -F (the KKT system's first block at the
 * equilibrium; minimum norm where the equations are dependent).  H is one dual pass per
 * column of the KKT residual G = F + Φ_qᵀ μ, with Φ_qᵀ μ formed as generalized forces:
 * the μ term (constraint force times curvature) comes with it. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lapacke.h>

#include "src/solve/kkt.h"
#include "src/base/vector.h"

/* The generic angle at which a prescribed joint is turned for the steady-state test (the
 * value steady.c uses). */
#define TURNED 0.7309

static int coord_of_free(const spt_model *m, int i)
{
    return m->bodies[m->free_body[i]].coord;
}

int spti_kkt_ws_alloc(spti_kkt_ws *w, int n, int m)
{
    memset(w, 0, sizeof *w);
    if (m == 0)
        return 0;
    w->m = m;
    size_t nn = (size_t)n * n, mn = (size_t)m * n, mm = (size_t)m * m;
    size_t total = 3 * (size_t)m + 2 * mn + mm + (size_t)(m < n ? m : n) + nn + nn +
                   4 * nn + nn + 2 * mn + 6 * (size_t)n + 2 * (size_t)m;
    double *b = calloc(total + 1, sizeof *b);
    if (!b)
        return -1;
    w->phi = b, b += m;
    w->mu = b, b += m;
    w->dmu = b, b += m;
    w->J = b, b += mn;
    w->A = b, b += mn;
    w->U = b, b += mm;
    w->sv = b, b += (m < n ? m : n);
    w->VT = b, b += nn;
    w->N = b, b += nn;
    w->H = b, b += nn;
    w->Mt = b, b += nn;
    w->Ct = b, b += nn;
    w->X = b, b += nn;
    w->phir = b, b += nn;
    w->nu = b, b += mn;
    w->w = b, b += mn;
    w->g = b, b += n;
    w->dz = b, b += n;
    w->trial = b, b += n;
    w->v1 = b, b += n;
    w->v2 = b, b += n;
    w->v3 = b, b += n;
    w->c1 = b, b += m;
    w->c2 = b;
    w->phid = calloc(2 * (size_t)m, sizeof *w->phid);
    w->phih = calloc(2 * (size_t)m, sizeof *w->phih);
    w->phi2 = calloc(2 * (size_t)m, sizeof *w->phi2);
    w->phi4 = calloc(2 * (size_t)m, sizeof *w->phi4);
    w->nuR = calloc(4 * mn, sizeof *w->nuR);
    if (!w->phid || !w->phih || !w->phi2 || !w->phi4 || !w->nuR)
        return -1;
    w->mu2 = w->phi2 + m;
    w->mu4 = w->phi4 + m;
    w->nuL = w->nuR + mn, w->Wx = w->nuL + mn, w->Wy = w->Wx + mn;
    w->mud = w->phid + m;
    w->muh = w->phih + m;
    double opt = 0;
    w->lwork = 5 * (m > n ? m : n) + 1;
    if (LAPACKE_dgesvd_work(LAPACK_COL_MAJOR, 'A', 'A', m, n, w->A, m, w->sv, w->U, m, w->VT,
                            n, &opt, -1) == 0 &&
        opt > w->lwork)
        w->lwork = (int)opt;
    w->work = malloc((size_t)w->lwork * sizeof *w->work);
    return w->work ? 0 : -1;
}

void spti_kkt_ws_free(spti_kkt_ws *w)
{
    free(w->phi);
    free(w->phid);
    free(w->phih);
    free(w->phi2);
    free(w->phi4);
    free(w->nuR);
    free(w->work);
    memset(w, 0, sizeof *w);
}

/* ------------------------------------------------------------ evaluation ---- */

void spti_kkt_phi(spt_data *d, const double *q, double *phi)
{
    const spt_model *m = d->m;
    spti_mech_load_real(m, &d->pr, q, d->pres_value, &d->sr);
    spti_mech_positions_real(m, &d->pr, d->sr.q, d->sr.fr);
    spti_mech_constraints_real(m, &d->pr, d->sr.fr, phi);
}

/* Φ's tangent at q along tan with parameters P; phi (if not NULL) gets the value. */
static void phi_dual_at(spt_data *d, const params_dual *P, const double *q, const double *tan,
                        double *out, double *phi)
{
    const spt_model *m = d->m;
    spti_mech_load_dual(m, P, q, d->pres_value, &d->sd);
    for (int k = 0; tan && k < d->n; k++)
        d->sd.q[coord_of_free(m, k)].d = tan[k];
    spti_mech_positions_dual(m, P, d->sd.q, d->sd.fr);
    spti_mech_constraints_dual(m, P, d->sd.fr, d->kkt.phid);
    for (int i = 0; i < d->kkt.m; i++) {
        out[i] = d->kkt.phid[i].d;
        if (phi)
            phi[i] = d->kkt.phid[i].v;
    }
}

void spti_kkt_phi_dual(spt_data *d, const params_dual *P, const double *tan, double *out)
{
    phi_dual_at(d, P, d->q, tan, out, NULL);
}

/* The passes of Φ_q's and H's columns, a width each (src/solve/kkt_columns_tpl.h). */
#define COL_SUFFIX dual
#define COL_NUM ad_dual
#define COL_CONST dual_const
#define COL_LANE(x, l) (&(x).d)[l] /* l = 0 */
#define COL_PARAMS pd
#define COL_STATE sd
#define COL_PHI phid
#define COL_MU mud
#include "src/solve/kkt_columns_tpl.h"
#undef COL_SUFFIX
#undef COL_NUM
#undef COL_CONST
#undef COL_LANE
#undef COL_PARAMS
#undef COL_STATE
#undef COL_PHI
#undef COL_MU

#define COL_SUFFIX dual2
#define COL_NUM ad_dual2
#define COL_CONST dual2_const
#define COL_LANE(x, l) (x).d[l]
#define COL_PARAMS pd2
#define COL_STATE sd2
#define COL_PHI phi2
#define COL_MU mu2
#include "src/solve/kkt_columns_tpl.h"
#undef COL_SUFFIX
#undef COL_NUM
#undef COL_CONST
#undef COL_LANE
#undef COL_PARAMS
#undef COL_STATE
#undef COL_PHI
#undef COL_MU

#define COL_SUFFIX dual4
#define COL_NUM ad_dual4
#define COL_CONST dual4_const
#define COL_LANE(x, l) (x).d[l]
#define COL_PARAMS pd4
#define COL_STATE sd4
#define COL_PHI phi4
#define COL_MU mu4
#include "src/solve/kkt_columns_tpl.h"
#undef COL_SUFFIX
#undef COL_NUM
#undef COL_CONST
#undef COL_LANE
#undef COL_PARAMS
#undef COL_STATE
#undef COL_PHI
#undef COL_MU

void spti_kkt_jacobian(spt_data *d, const double *q, double *phi, double *J)
{
    for (int k0 = 0, w; k0 < d->n; k0 += w) {
        w = spti_column_width(d->n - k0);
        SPTI_BY_WIDTH(w, phi_columns, d, q, k0, w, k0 == 0 ? phi : NULL, J);
    }
}

void spti_kkt_phi_hdual(spt_data *d, const params_hdual *P, const double *e1, const double *e2,
                        double *out12)
{
    const spt_model *m = d->m;
    spti_mech_load_hdual(m, P, d->q, d->pres_value, &d->sh);
    for (int k = 0; k < d->n; k++) {
        ad_hdual *x = &d->sh.q[coord_of_free(m, k)];
        x->e1 = e1 ? e1[k] : 0;
        x->e2 = e2 ? e2[k] : 0;
    }
    spti_mech_positions_hdual(m, P, d->sh.q, d->sh.fr);
    spti_mech_constraints_hdual(m, P, d->sh.fr, d->kkt.phih);
    for (int i = 0; i < d->kkt.m; i++)
        out12[i] = d->kkt.phih[i].e12;
}

void spti_kkt_residual(spt_data *d, const double *q, const double *mu, double *G)
{
    const spt_model *m = d->m;
    spti_mech_load_real(m, &d->pr, q, d->pres_value, &d->sr);
    spti_mech_inverse_real(m, &d->pr, d->sr.q, d->sr.qd, d->sr.qdd, 0, d->sr.fr, d->sr.tau);
    spti_mech_constraint_forces_real(m, &d->pr, d->sr.fr, mu, d->sr.tau);
    for (int i = 0; i < d->n; i++)
        G[i] = d->sr.tau[coord_of_free(m, i)];
}

/* G's tangent at q along tan (params P, μ fixed); G (if not NULL) gets the value. */
static void G_dual_at(spt_data *d, const params_dual *P, const double *q, const double *tan,
                      const double *mu, double *out, double *G)
{
    const spt_model *m = d->m;
    spti_mech_load_dual(m, P, q, d->pres_value, &d->sd);
    for (int k = 0; tan && k < d->n; k++)
        d->sd.q[coord_of_free(m, k)].d = tan[k];
    for (int i = 0; i < d->kkt.m; i++)
        d->kkt.mud[i] = dual_const(mu[i]);
    spti_mech_inverse_dual(m, P, d->sd.q, d->sd.qd, d->sd.qdd, 0, d->sd.fr, d->sd.tau);
    spti_mech_constraint_forces_dual(m, P, d->sd.fr, d->kkt.mud, d->sd.tau);
    for (int i = 0; i < d->n; i++) {
        ad_dual t = d->sd.tau[coord_of_free(m, i)];
        out[i] = t.d;
        if (G)
            G[i] = t.v;
    }
}

void spti_kkt_G_dual(spt_data *d, const params_dual *P, const double *tan, const double *mu,
                     double *out)
{
    G_dual_at(d, P, d->q, tan, mu, out, NULL);
}

void spti_kkt_Q_hdual(spt_data *d, const params_hdual *P, const double *aq, const double *av,
                      const double *aa, const double *vq, const double *dmu, double *out12)
{
    const spt_model *m = d->m;
    spti_mech_load_hdual(m, P, d->q, d->pres_value, &d->sh);
    for (int k = 0; k < d->n; k++) {
        int c = coord_of_free(m, k);
        d->sh.q[c].e1 = aq ? aq[k] : 0;
        d->sh.q[c].e2 = vq ? vq[k] : 0;
        d->sh.qd[c].e1 = av ? av[k] : 0;
        d->sh.qdd[c].e1 = aa ? aa[k] : 0;
    }
    for (int i = 0; i < d->kkt.m; i++)
        d->kkt.muh[i] = hdual_seed(d->kkt.mu[i], 0.0, dmu ? dmu[i] : 0.0, 0.0);
    spti_mech_inverse_hdual(m, P, d->sh.q, d->sh.qd, d->sh.qdd, 0, d->sh.fr, d->sh.tau);
    spti_mech_constraint_forces_hdual(m, P, d->sh.fr, d->kkt.muh, d->sh.tau);
    for (int i = 0; i < d->n; i++)
        out12[i] = d->sh.tau[coord_of_free(m, i)].e12;
}

void spti_kkt_G_hdual(spt_data *d, const params_hdual *P, const double *e1, const double *e2,
                      const double *dmu, double *out12)
{
    spti_kkt_Q_hdual(d, P, e1, NULL, NULL, e2, dmu, out12);
}

void spti_kkt_hessian(spt_data *d, const double *q, const double *mu, double *G, double *H)
{
    for (int k0 = 0, w; k0 < d->n; k0 += w) {
        w = spti_column_width(d->n - k0);
        SPTI_BY_WIDTH(w, G_columns, d, q, mu, k0, w, k0 == 0 ? G : NULL, H);
    }
}

/* --------------------------------------------------------- factorization ---- */

static int min_mn(const spt_data *d)
{
    return d->kkt.m < d->n ? d->kkt.m : d->n;
}

/* The numerical rank: singular values above rank_tol times the largest. */
static int numerical_rank(const spt_data *d)
{
    const double *s = d->kkt.sv;
    int r = 0, k = min_mn(d);
    while (r < k && s[0] > 0 && s[r] > d->opts.rank_tol * s[0])
        r++;
    return r;
}

int spti_kkt_factor(spt_data *d, int *rank)
{
    spti_kkt_ws *w = &d->kkt;
    int n = d->n, mc = w->m;
    memcpy(w->A, w->J, (size_t)mc * n * sizeof *w->A);
    int info = LAPACKE_dgesvd_work(LAPACK_COL_MAJOR, 'A', 'A', mc, n, w->A, mc, w->sv, w->U, mc,
                                   w->VT, n, w->work, w->lwork);
    if (info != 0)
        return spti_data_fail(d, SPT_ELAPACK, "dgesvd failed on the loop constraints (info %d)",
                              info);
    /* N: the right singular vectors beyond the rank, as columns */
    int r = w->rank, nd = n - r;
    for (int c = 0; c < nd; c++)
        for (int k = 0; k < n; k++)
            w->N[k + (size_t)n * c] = w->VT[(r + c) + (size_t)n * k];
    if (rank)
        *rank = numerical_rank(d);
    return SPT_OK;
}

/* x = J⁺ y over the first r singular values (those that are not zero). */
static void pinv_r(const spt_data *d, int r, const double *y, double *x)
{
    const spti_kkt_ws *w = &d->kkt;
    int n = d->n, mc = w->m;
    memset(x, 0, (size_t)n * sizeof *x);
    for (int i = 0; i < r; i++) {
        if (!(w->sv[i] > 0))
            continue;
        double c = 0;
        for (int k = 0; k < mc; k++)
            c += w->U[k + (size_t)mc * i] * y[k];
        c /= w->sv[i];
        for (int k = 0; k < n; k++)
            x[k] += c * w->VT[i + (size_t)n * k];
    }
}

void spti_kkt_pinv(const spt_data *d, const double *y, double *x)
{
    pinv_r(d, d->kkt.rank, y, x);
}

void spti_kkt_pinv_t(const spt_data *d, const double *x, double *y)
{
    const spti_kkt_ws *w = &d->kkt;
    int n = d->n, mc = w->m;
    memset(y, 0, (size_t)mc * sizeof *y);
    for (int i = 0; i < w->rank; i++) {
        if (!(w->sv[i] > 0))
            continue;
        double c = 0;
        for (int k = 0; k < n; k++)
            c += w->VT[i + (size_t)n * k] * x[k];
        c /= w->sv[i];
        for (int k = 0; k < mc; k++)
            y[k] += c * w->U[k + (size_t)mc * i];
    }
}

void spti_kkt_multipliers(spt_data *d, const double *F)
{
    spti_kkt_pinv_t(d, F, d->kkt.mu);
    for (int k = 0; k < d->kkt.m; k++)
        d->kkt.mu[k] = -d->kkt.mu[k];
}

void spti_kkt_reduce(spt_data *d, const double *A, double *R)
{
    int n = d->n, nd = d->nd;
    const double *N = d->kkt.N;
    double *X = d->kkt.X;
    /* X = A N (n x nd), R = Nᵀ X */
    for (int c = 0; c < nd; c++)
        for (int i = 0; i < n; i++) {
            double s = 0;
            for (int k = 0; k < n; k++)
                s += A[i + (size_t)n * k] * N[k + (size_t)n * c];
            X[i + (size_t)n * c] = s;
        }
    for (int c = 0; c < nd; c++)
        for (int r = 0; r < nd; r++) {
            double s = 0;
            for (int k = 0; k < n; k++)
                s += N[k + (size_t)n * r] * X[k + (size_t)n * c];
            R[r + (size_t)nd * c] = s;
        }
}

static double norm2(const double *v, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += v[i] * v[i];
    return sqrt(s);
}

double spti_kkt_length_scale(spt_data *d, const double *q)
{
    const spt_model *m = d->m;
    spti_mech_load_real(m, &d->pr, q, d->pres_value, &d->sr);
    spti_mech_positions_real(m, &d->pr, d->sr.q, d->sr.fr);
    double L = 0;
    for (int i = 0; i < m->nloop; i++) {
        const spt_loop *l = &m->loops[i].def;
        const int bodies[2] = {l->body, l->to};
        const spt_expr *pts[2] = {l->at, l->to_at};
        for (int s = 0; s < 2; s++) {
            const frame_real *f = &d->sr.fr[bodies[s]];
            double p[3];
            for (int k = 0; k < 3; k++) {
                p[k] = f->o[k];
                for (int c = 0; c < 3; c++)
                    p[k] += f->R[k + 3 * c] * d->pr.tape[pts[s][c]];
            }
            L = fmax(L, norm2(p, 3));
        }
    }
    return 1 + L;
}

/* -------------------------------------------------------------- assembly ---- */

/* Gauss-Newton with minimum-norm steps dq = -Φ_q⁺ Φ (over the numerical rank at each
 * iterate) and a backtracking line search on |Φ|.  0 when max |Φ| <= tol at q (then
 * kkt.phi and kkt.J are Φ and Φ_q there), 1 when it stalls or runs out of steps. */
static int gauss_newton(spt_data *d, double *q, double tol)
{
    spti_kkt_ws *w = &d->kkt;
    int n = d->n, mc = w->m;
    double *dq = w->dz, *qt = w->trial, *pt = w->c2;
    for (int it = 0; it <= d->opts.assembly_iter; it++) {
        spti_kkt_jacobian(d, q, w->phi, w->J);
        double res = spti_max_abs(w->phi, mc);
        if (!isfinite(res))
            return 1;
        if (res <= tol)
            return 0;
        if (it == d->opts.assembly_iter)
            break;
        int r = 0;
        if (spti_kkt_factor(d, &r))
            return 1;
        pinv_r(d, r, w->phi, dq);
        double f0 = norm2(w->phi, mc), t = 1;
        int accepted = 0;
        for (int ls = 0; ls < 40 && !accepted; ls++, t *= 0.5) {
            for (int i = 0; i < n; i++)
                qt[i] = q[i] - t * dq[i];
            spti_kkt_phi(d, qt, pt);
            double ft = norm2(pt, mc);
            accepted = isfinite(ft) && ft <= (1 - 1e-4 * t) * f0;
        }
        if (!accepted)
            return 1;
        memcpy(q, qt, (size_t)n * sizeof *q);
    }
    return 1;
}

int spti_kkt_close(spt_data *d, double *q)
{
    return gauss_newton(d, q, d->opts.assembly_tol * spti_kkt_length_scale(d, q));
}

int spti_kkt_assemble(spt_data *d, double *q)
{
    const spt_model *m = d->m;
    double L = spti_kkt_length_scale(d, q);
    if (!isfinite(L))
        return spti_data_fail(d, SPT_EDOMAIN, "the loops' points are not finite at this q");
    if (gauss_newton(d, q, d->opts.assembly_tol * L) == 0)
        return SPT_OK;
    /* the loop furthest from closing, in metres or (axes) in degrees */
    double *phi = d->kkt.phi;
    spti_kkt_phi(d, q, phi);
    int worst = 0;
    double wpos = 0, wang = 0, wscore = -1;
    for (int i = 0; i < m->nloop; i++) {
        const loop_info *li = &m->loops[i];
        double pos = norm2(&phi[li->row], 3);
        double ang = li->def.type == SPT_LOOP_HINGE
                         ? asin(fmin(1.0, norm2(&phi[li->row + 3], 2))) * 180 / 3.14159265358979323846
                         : 0;
        double score = fmax(pos / L, ang / 180);
        if (!(score <= wscore))
            worst = i, wpos = pos, wang = ang, wscore = score;
    }
    const spt_loop *l = &m->loops[worst].def;
    if (!isfinite(wscore))
        return spti_error_set(&d->error, SPT_EDOMAIN, l->line, l->col,
                              "loop '%s': the constraint is not finite here", l->name);
    if (wpos / L >= wang / 180)
        return spti_error_set(&d->error, SPT_ELOOP, l->line, l->col,
                              "loop '%s' cannot be closed from these joint values: its two "
                              "points stay %.6g m apart where Gauss-Newton ends (links too "
                              "short to reach, or the joints' initial values too far from a "
                              "closed configuration)",
                              l->name, wpos);
    return spti_error_set(&d->error, SPT_ELOOP, l->line, l->col,
                          "loop '%s' cannot be closed from these joint values: its axes stay "
                          "%.6g degrees from parallel where Gauss-Newton ends (the joints' "
                          "initial values too far from a closed configuration?)",
                          l->name, wang);
}

void spti_kkt_setup(spt_data *d)
{
    spti_kkt_ws *w = &d->kkt;
    d->nd = d->n;
    if (!w->m)
        return;
    w->rank = 0;
    double *q = w->v1;
    memcpy(q, d->q, (size_t)d->n * sizeof *q);
    int r = min_mn(d);
    if (spti_data_prepare(d) == SPT_OK) {
        spti_kkt_close(d, q);
        spti_kkt_jacobian(d, q, w->phi, w->J);
        if (spti_kkt_factor(d, &r) != SPT_OK)
            r = min_mn(d);
    }
    w->rank = r;
    d->nd = d->n - r;
    spti_error_clear(&d->error);
}

/* ---------------------------------------------------------- linearization ---- */

static double frobenius(const double *A, int n)
{
    double s = 0;
    for (int i = 0; i < n * n; i++)
        s += A[i] * A[i];
    return sqrt(s);
}

/* x_j = N φ_j into d->phi (n x nd), the largest component of each positive. */
static void mode_shapes(spt_data *d)
{
    int n = d->n, nd = d->nd;
    const double *N = d->kkt.N;
    double *phir = d->kkt.phir;
    for (int j = 0; j < nd; j++) {
        double *x = &d->phi[(size_t)n * j], *p = &phir[(size_t)nd * j];
        int imax = 0;
        for (int i = 0; i < n; i++) {
            double s = 0;
            for (int c = 0; c < nd; c++)
                s += N[i + (size_t)n * c] * p[c];
            x[i] = s;
            if (fabs(x[i]) > fabs(x[imax]) * (1 + 1e-12))
                imax = i;
        }
        if (x[imax] < 0) {
            for (int i = 0; i < n; i++)
                x[i] = -x[i];
            for (int c = 0; c < nd; c++)
                p[c] = -p[c];
        }
    }
}

/* Nᵀ v (nd) into out. */
static void reduce_vector(const spt_data *d, const double *v, double *out)
{
    int n = d->n;
    for (int c = 0; c < d->nd; c++) {
        double s = 0;
        for (int k = 0; k < n; k++)
            s += d->kkt.N[k + (size_t)n * c] * v[k];
        out[c] = s;
    }
}

/* The rank at d->q (Φ_q factored) must be the one the degrees of freedom were counted
 * with: otherwise a singular configuration. */
static int same_rank(spt_data *d, int r)
{
    const spti_kkt_ws *w = &d->kkt;
    if (r == w->rank)
        return SPT_OK;
    return spti_data_fail(d, SPT_ERANK,
                          "singular configuration: the loop constraints have rank %d here, not "
                          "%d as at the initial configuration (the mechanism is folded or at a "
                          "toggle position, where its degrees of freedom change; smallest "
                          "singular values %.3g and %.3g of %.3g)",
                          r, w->rank, w->sv[w->rank > 0 ? w->rank - 1 : 0],
                          w->rank < min_mn(d) ? w->sv[w->rank] : 0.0, w->sv[0]);
}

/* The tree's H (with the μ term), M and C at d->q, reduced to M̂, K̂, Ĉ; K̂ checked for
 * symmetry (as a tree's, linearize.c) and symmetrised. */
static int reduced_matrices(spt_data *d, int gyro)
{
    spti_kkt_ws *w = &d->kkt;
    int n = d->n, nd = d->nd;
    spti_eval_residual(d, d->q, d->F);
    spti_kkt_multipliers(d, d->F);
    spti_kkt_hessian(d, d->q, w->mu, NULL, w->H);
    spti_eval_mass(d, d->q, w->Mt);
    if (gyro)
        spti_eval_gyro(d, d->q, w->Ct);
    else
        memset(w->Ct, 0, (size_t)n * n * sizeof *w->Ct);
    spti_kkt_reduce(d, w->H, d->K);
    spti_kkt_reduce(d, w->Mt, d->M);
    spti_kkt_reduce(d, w->Ct, d->C);
    for (int i = 0; i < nd * nd; i++)
        if (!isfinite(d->K[i]) || !isfinite(d->M[i]) || !isfinite(d->C[i]))
            return spti_data_fail(d, SPT_EDOMAIN, "the linearized matrices are not finite");
    double kmax = 0, asym = 0;
    for (int j = 0; j < nd; j++)
        for (int i = 0; i < nd; i++) {
            kmax = fmax(kmax, fabs(d->K[i + nd * j]));
            asym = fmax(asym, fabs(d->K[i + nd * j] - d->K[j + nd * i]));
        }
    if (asym > d->opts.symmetry_tol * fmax(kmax, spti_force_scale(d) * 1e-3))
        return spti_data_fail(d, SPT_EASYM,
                              "stiffness matrix on the loops' independent directions is not "
                              "symmetric (max |K - Kᵀ| = %g, max |K| = %g)",
                              asym, kmax);
    for (int j = 0; j < nd; j++)
        for (int i = 0; i < j; i++) {
            double s = 0.5 * (d->K[i + nd * j] + d->K[j + nd * i]);
            d->K[i + nd * j] = d->K[j + nd * i] = s;
        }
    return SPT_OK;
}

int spti_kkt_linearize(spt_data *d, int gyro)
{
    spti_kkt_ws *w = &d->kkt;
    int nd = d->nd, r = 0, status;
    d->linearization++; /* K, M, C and the modes are new from here on (linearize.c) */
    if (nd <= 0)
        return spti_data_fail(d, SPT_EMODEL, "the loops leave the mechanism no degree of "
                                             "freedom: nothing to solve for");
    /* closed first; the assembly leaves Φ and Φ_q at d->q */
    if ((status = spti_kkt_assemble(d, d->q)) || (status = spti_kkt_factor(d, &r)) ||
        (status = same_rank(d, r)) || (status = reduced_matrices(d, gyro)) ||
        (status = spti_modes_solve_dim(d, nd, d->K, d->M, d->opts.stability_tol, w->phir)))
        return status;
    mode_shapes(d);
    reduce_vector(d, d->F, w->g);
    d->gyro_norm = frobenius(d->C, nd);
    double km = frobenius(d->K, nd) * frobenius(d->M, nd);
    d->gyro_ratio = km > 0 ? d->gyro_norm / sqrt(km) : 0;
    memcpy(d->q_lin, d->q, (size_t)d->n * sizeof *d->q);
    d->linearized = 1;
    d->sens.splits_known = 0;
    return SPT_OK;
}

/* ---------------------------------------------------------- steady state ---- */

int spti_kkt_steady(spt_data *d, const double *q, double tol, double scale)
{
    const spt_model *m = d->m;
    int status = spti_steady_check(d, q, tol, scale, 0);
    if (status)
        return status;
    double L = spti_kkt_length_scale(d, q);
    double *p0 = d->kkt.c1, *pt = d->kkt.c2;
    spti_kkt_phi(d, q, p0);
    for (int k = 0; k < m->npres; k++) {
        d->pres_value[k] = TURNED;
        spti_kkt_phi(d, q, pt);
        d->pres_value[k] = 0.0;
        /* Φ is in world axes and turns with the shaft; how far a loop is open (the
         * distance of its points, the angle of its axes) must not change */
        for (int i = 0; i < m->nloop; i++) {
            const loop_info *li = &m->loops[i];
            int hinge = li->def.type == SPT_LOOP_HINGE;
            double moved = fabs(norm2(&pt[li->row], 3) - norm2(&p0[li->row], 3)) / L;
            if (hinge)
                moved = fmax(moved, fabs(norm2(&pt[li->row + 3], 2) - norm2(&p0[li->row + 3], 2)));
            if (moved > tol)
                return spti_error_set(&d->error, SPT_ENOSTEADY, li->def.line, li->def.col,
                                      "no steady state: loop '%s' changes (by %.3g of the "
                                      "mechanism's size) as prescribed joint '%s' turns: a "
                                      "loop between a spinning body and one that does not "
                                      "spin with it has no steady spin",
                                      li->name, moved, m->bodies[m->pres_body[k]].joint.name);
        }
    }
    return SPT_OK;
}

void spti_kkt_copy(spt_data *dst, const spt_data *src)
{
    const spti_kkt_ws *s = &src->kkt;
    spti_kkt_ws *t = &dst->kkt;
    dst->nd = src->nd;
    if (!s->m)
        return;
    int n = src->n, mc = s->m;
    size_t dbl = sizeof(double), nn = (size_t)n * n, mn = (size_t)mc * n;
    t->rank = s->rank;
    memcpy(t->phi, s->phi, (size_t)mc * dbl);
    memcpy(t->mu, s->mu, (size_t)mc * dbl);
    memcpy(t->J, s->J, mn * dbl);
    memcpy(t->U, s->U, (size_t)mc * mc * dbl);
    memcpy(t->sv, s->sv, (size_t)min_mn(src) * dbl);
    memcpy(t->VT, s->VT, nn * dbl);
    memcpy(t->N, s->N, nn * dbl);
    memcpy(t->H, s->H, nn * dbl);
    memcpy(t->Mt, s->Mt, nn * dbl);
    memcpy(t->Ct, s->Ct, nn * dbl);
    memcpy(t->phir, s->phir, nn * dbl);
    memcpy(t->g, s->g, (size_t)n * dbl);
}

/* ------------------------------------------------------------ public API ---- */

int spt_ndof(const spt_data *d)
{
    return d ? d->nd : 0;
}

int spt_constraint_rank(const spt_data *d)
{
    return d ? d->kkt.rank : 0;
}

int spt_assemble(spt_data *d)
{
    if (!d)
        return SPT_EINVAL;
    if (!d->kkt.m)
        return SPT_OK;
    int status = spti_data_prepare(d);
    if (status)
        return status;
    d->linearized = 0;
    return spti_kkt_assemble(d, d->q);
}

int spt_constraint_residual(spt_data *d, double *phi)
{
    if (!d || (!phi && d->kkt.m))
        return SPT_EINVAL;
    if (!d->kkt.m)
        return SPT_OK;
    int status = spti_data_prepare(d);
    if (status)
        return status;
    spti_kkt_phi(d, d->q, phi);
    for (int i = 0; i < d->kkt.m; i++)
        if (!isfinite(phi[i]))
            return spti_data_fail(d, SPT_EDOMAIN, "the loop constraints are not finite at this q");
    return SPT_OK;
}

const double *spt_constraint_forces(const spt_data *d)
{
    return d && d->kkt.m ? d->kkt.mu : NULL;
}
