/* Tolerances and their correlation (DESIGN Sec. 6): the checks every statistics call
 * and the critical-speed scatter share, σ of a tolerance, the correlation matrix. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "src/base/error.h"
#include "src/base/linalg.h"
#include "src/model/model.h"

int spti_tolerances_check(const spt_model *m, int ntol, const spt_tolerance *tol,
                          const double *R, spt_error *err)
{
    if (ntol < 0 || (ntol > 0 && !tol))
        return spti_error_set(err, SPT_EINVAL, 0, 0, "tolerances: bad count or NULL");
    for (int i = 0; i < ntol; i++) {
        const spt_tolerance *t = &tol[i];
        if (t->param < 0 || t->param >= m->nparam)
            return spti_error_set(err, SPT_EINVAL, 0, 0,
                                  "tolerance %d: parameter index %d out of range", i, t->param);
        if (!(t->tol >= 0) || !isfinite(t->tol) ||
            (t->dist != SPT_DIST_NORMAL && t->dist != SPT_DIST_UNIFORM))
            return spti_error_set(err, SPT_EINVAL, 0, 0,
                                  "tolerance on '%s': tol must be finite and >= 0, dist normal "
                                  "or uniform",
                                  m->param_names[t->param]);
    }
    for (int i = 0; R && i < ntol; i++)
        for (int k = 0; k < ntol; k++) {
            double r = R[i + ntol * k];
            if ((i == k && r != 1) || r != R[k + ntol * i] || !(fabs(r) <= 1))
                return spti_error_set(err, SPT_EINVAL, 0, 0,
                                      "the correlation matrix needs a unit diagonal, symmetry "
                                      "and coefficients in [-1, 1]");
        }
    return SPT_OK;
}

double spti_tolerance_sigma(const spt_tolerance *t, double value)
{
    double T = t->relative ? t->tol * fabs(value) : t->tol;
    /* normal: ±T holds 99.73 % of parts (3σ); uniform on [-T, T]: σ = T/√3 */
    return t->dist == SPT_DIST_UNIFORM ? T / sqrt(3.0) : T / 3.0;
}

/* The root of i's group (path halving). */
static int group_root(int *up, int i)
{
    while (up[i] != i)
        i = up[i] = up[up[i]];
    return i;
}

int spti_pairs_psd(int ntol, int npair, const int *pa, const int *pb, const double *rho,
                   int *group)
{
    if (group)
        *group = 0;
    if (npair == 0 || ntol == 0)
        return 1;
    size_t nt = (size_t)ntol;
    int *up = malloc((5 * nt + 2) * sizeof *up);
    int *pair_at = malloc((size_t)npair * sizeof *pair_at);
    if (!up || !pair_at) {
        free(up);
        free(pair_at);
        return -SPT_ENOMEM;
    }
    /* start: ntol + 1, member, local: ntol, cursor: ntol + 1 */
    int *start = up + nt, *member = start + nt + 1, *local = member + nt, *cursor = local + nt;
    /* groups of tolerances linked by pairs: the matrix is block diagonal over them */
    for (int i = 0; i < ntol; i++)
        up[i] = i;
    for (int c = 0; c < npair; c++) {
        int x = group_root(up, pa[c]), y = group_root(up, pb[c]);
        if (x != y)
            up[x] = y;
    }
    for (int i = 0; i < ntol; i++)
        up[i] = group_root(up, i);
    /* each group's members together, in order (a counting sort by root) */
    memset(start, 0, (nt + 1) * sizeof *start);
    for (int i = 0; i < ntol; i++)
        start[up[i] + 1]++;
    for (int i = 0; i < ntol; i++)
        start[i + 1] += start[i];
    memcpy(cursor, start, (nt + 1) * sizeof *cursor);
    for (int i = 0; i < ntol; i++) {
        local[i] = cursor[up[i]] - start[up[i]];
        member[cursor[up[i]]++] = i;
    }
    /* the pairs by group, in their order (a pair given twice: the last one wins) */
    int *pstart = cursor; /* reused: ntol + 1 */
    memset(pstart, 0, (nt + 1) * sizeof *pstart);
    for (int c = 0; c < npair; c++)
        pstart[up[pa[c]] + 1]++;
    for (int i = 0; i < ntol; i++)
        pstart[i + 1] += pstart[i];
    int result = 1, worst = 0;
    double *A = NULL, *w = NULL;
    {
        /* counting-sort positions: pair_at[pstart[r] ..] for group r */
        int *next = member; /* reuse: ntol entries suffice for the roots' cursors */
        for (int i = 0; i < ntol; i++)
            next[i] = pstart[i];
        for (int c = 0; c < npair; c++)
            pair_at[next[up[pa[c]]]++] = c;
    }
    for (int r = 0; r < ntol && result == 1; r++) {
        int k = start[r + 1] - start[r];
        if (k < 2)
            continue;
        worst = k > worst ? k : worst;
        if (k > SPT_MAX_CORRELATED) {
            result = -SPT_EMODEL;
            break;
        }
        double *nA = realloc(A, (size_t)k * k * sizeof *A);
        if (nA)
            A = nA;
        double *nw = nA ? realloc(w, (size_t)k * sizeof *w) : NULL;
        if (nw)
            w = nw;
        if (!nA || !nw) {
            result = -SPT_ENOMEM;
            break;
        }
        for (int j = 0; j < k; j++)
            for (int i = 0; i < k; i++)
                A[i + (size_t)k * j] = i == j;
        for (int c = pstart[r]; c < pstart[r + 1]; c++) {
            int e = pair_at[c], i = local[pa[e]], j = local[pb[e]];
            A[i + (size_t)k * j] = A[j + (size_t)k * i] = rho[e];
        }
        /* the test of spti_psd_factor, on this block: no eigenvalue below -1e-10 */
        if (spti_sym_eigenvalues(k, A, w) || w[0] < -1e-10)
            result = 0;
    }
    if (group)
        *group = worst;
    free(up);
    free(pair_at);
    free(A);
    free(w);
    return result;
}

/* The verdict of spti_pairs_psd as a status with the message in err. */
static int psd_status(const spt_model *m, int psd, int group, spt_error *err)
{
    if (psd == 1)
        return SPT_OK;
    if (psd == -SPT_ENOMEM)
        return spti_error_set(err, SPT_ENOMEM, 0, 0, "out of memory");
    if (psd < 0)
        return spti_error_set(err, SPT_EMODEL, m->corr_line, m->corr_col,
                              "%d tolerances are linked by correlations into one group: at "
                              "most %d can be (checking the matrix costs the cube of that "
                              "number)",
                              group, SPT_MAX_CORRELATED);
    return spti_error_set(err, SPT_EMODEL, m->corr_line, m->corr_col,
                          "the correlation matrix of the tolerances is not positive "
                          "semi-definite");
}

int spt_correlation_matrix(const spt_model *m, int ntol, const spt_tolerance *tol, double *R,
                           spt_error *err)
{
    if (!m || ntol < 0 || (ntol > 0 && (!tol || !R)))
        return spti_error_set(err, SPT_EINVAL, 0, 0, "spt_correlation_matrix: bad arguments");
    for (int j = 0; j < ntol; j++)
        for (int i = 0; i < ntol; i++)
            R[i + (size_t)ntol * j] = i == j;
    if (ntol == 0 || m->ncorr == 0)
        return SPT_OK;
    /* each parameter's place among these tolerances (the last, if it has two) */
    int *at = malloc(((size_t)m->nparam + 3 * (size_t)m->ncorr) * sizeof *at);
    double *rho = malloc((size_t)m->ncorr * sizeof *rho);
    if (!at || !rho) {
        free(at);
        free(rho);
        return spti_error_set(err, SPT_ENOMEM, 0, 0, "out of memory");
    }
    int *pa = at + m->nparam, *pb = pa + m->ncorr, npair = 0;
    for (int p = 0; p < m->nparam; p++)
        at[p] = -1;
    for (int i = 0; i < ntol; i++)
        if (tol[i].param >= 0 && tol[i].param < m->nparam)
            at[tol[i].param] = i;
    for (int c = 0; c < m->ncorr; c++) {
        int ia = at[m->corr[c].a], ib = at[m->corr[c].b];
        if (ia < 0 || ib < 0)
            continue;
        R[ia + (size_t)ntol * ib] = R[ib + (size_t)ntol * ia] = m->corr[c].rho;
        pa[npair] = ia, pb[npair] = ib, rho[npair++] = m->corr[c].rho;
    }
    int group = 0, psd = spti_pairs_psd(ntol, npair, pa, pb, rho, &group);
    free(at);
    free(rho);
    return psd_status(m, psd, group, err);
}

int spti_correlation_validate(spt_model *m)
{
    if (m->ncorr == 0 || m->ntol == 0)
        return SPT_OK;
    int *pa = malloc(2 * (size_t)m->ncorr * sizeof *pa);
    double *rho = malloc((size_t)m->ncorr * sizeof *rho);
    if (!pa || !rho) {
        free(pa);
        free(rho);
        return spti_model_fail(m, SPT_ENOMEM, 0, 0, "out of memory");
    }
    int *pb = pa + m->ncorr;
    for (int c = 0; c < m->ncorr; c++) { /* both have tolerances (correlations_merge) */
        pa[c] = m->param_tol[m->corr[c].a];
        pb[c] = m->param_tol[m->corr[c].b];
        rho[c] = m->corr[c].rho;
    }
    int group = 0, psd = spti_pairs_psd(m->ntol, m->ncorr, pa, pb, rho, &group);
    free(pa);
    free(rho);
    return psd_status(m, psd, group, &m->err);
}
