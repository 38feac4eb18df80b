/* Mode tracking along a sweep (DESIGN Sec. 8): each mode's identity from one speed to
 * the next by its shape, beside the branch continuation it extends.
 *
 * A step matches the previous point's tracked modes (their shapes x, roots s and slopes
 * ds/dΩ, in tracked order) to the new point's sorted ones as an assignment on the cost
 *     c_jk = (1 - MAC_jk) + w ρ_jk,
 * MAC in the new point's M̂ (for a cluster of repeated roots, or a previous shape that
 * is only known up to its cluster's span, the mean cos² of the principal angles between
 * the two spans), ρ_jk = (δ_jk - δ*_j) / (δ_jk + δ*_j) with δ_jk = |s_k - s_pred_j|,
 * s_pred_j = s_j + h ds_j/dΩ and δ*_j the nearest root's δ: 0 for the root the
 * prediction lands nearest, towards 1 for roots much further than that one.  MAC decides
 * between modes of different shapes (a swap costs up to 2); the predictor, up to 2w for
 * a swap, decides where the shapes do not (a pair split from a cluster: the same span).
 *
 * A match is clear when exchanging any two modes' targets (not within one cluster,
 * where the choice does not matter) costs at least `margin` more and every matched MAC
 * is at least min_mac (the shapes moved little over the step).  Otherwise, and
 * wherever two modes' sorted places swap (a crossing, to be told from a veering), the
 * step is halved: the tracker solves the midpoint in its own workspace, from the
 * previous point's q moved along dq* / dΩ, and matches the two halves in turn (depth
 * first: a stack of pending speeds, the last of them the caller's point; a pending
 * midpoint is solved again from the new previous point when its turn comes).
 *
 * Repeated roots: the tracked shapes carried into a cluster are the previous shapes
 * projected onto its span (M̂-orthonormalized), so that where the cluster splits again
 * the match can tell them apart; at a first point in a cluster (or where the projections
 * do not span it) the shapes are the cluster's basis and are marked as known only up to
 * the span (a group), and the predictor tells the split modes apart.  Within a cluster
 * the tracked modes take the sorted places in the order of their previous slopes, which
 * the cluster's directional derivatives (ascending) then continue. */
#include <complex.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef CMPLX /* C11, but glibc defines it for GCC only (not for clang) */
#define CMPLX(x, y) __builtin_complex((double)(x), (double)(y))
#endif

#include "src/solve/data.h"

typedef double complex cplx;

/* Pending speeds of one step: the refinements nest at most this deep. */
#define STACK 64

/* A point as the match sees it: its modes in sorted order. */
typedef struct {
    double W;          /* the speed */
    cplx *Y;           /* len x n: column k = mode k's shape, M̂-orthonormal within a cluster */
    cplx *s;           /* n: roots (undamped: i ω_k) */
    cplx *ds;          /* n: ds/dΩ (NaN where it does not exist) */
    int *cluster;      /* n: the first mode of k's cluster of repeated roots */
    double *dq;        /* len: dq* / dΩ (0 where it does not exist) */
    double *tmp;       /* 2n: scratch of the slopes */
    const double *M;   /* len x len: M̂ (the workspace's; with closed loops the tree's M,
                          in which the shapes of all coordinates are M-orthonormal) */
    const double *q;   /* q* (the workspace's) */
} point;

struct spt_tracker {
    const spt_model *m;
    int n;             /* modes */
    int len;           /* coordinates: a shape's length (more than n with closed loops,
                          whose shapes are compared in all the tree's coordinates: the
                          independent directions' basis is not continuous in Omega) */
    spt_track_options o;
    spt_data *w;       /* the midpoints' workspace */
    point pt[2];       /* 0: the caller's point, 1: a midpoint */
    /* the previous point, in tracked order */
    int have;
    double W;
    cplx *X, *s, *ds;  /* len x n shapes; n roots and slopes */
    int *group;        /* n: -1, or the smallest tracked index of the modes whose shapes
                          are known only up to their common span */
    int *pos;          /* n: sorted index (the permutation) */
    int *clu;          /* n: the sorted index of its cluster's first mode */
    int *rank;         /* n: its sorted index at the last point where it was not in a
                          cluster (-1: none yet), at the speed rank_W */
    double *rank_W;
    double *q, *dq;    /* len each */
    /* the last step's results */
    int *flags;
    double *mac;
    int refinements, points;
    double worst;              /* the lowest matched MAC of the last match */
    char note[SPT_ERROR_TEXT];
    /* match scratch */
    cplx *Xo, *MY, *P;         /* len x n each */
    cplx *G;                   /* n x n */
    cplx *v;                   /* len */
    double *S, *cost;          /* n x n each */
    double *score;             /* n: the matched MAC */
    int *perm, *lb, *rb, *nl, *nr;        /* n each */
    int *lowm, *xm;            /* n each: in a swap cheaper than the margin; in a crossing */
    int *cur, *best;           /* n each: exhaustive search */
    double *hu, *hv, *minv;    /* n + 1 each: Hungarian */
    int *hp, *way;             /* n + 1 each */
    unsigned char *used;       /* n + 1 */
    void *block;               /* owns all of the above */
};

void spt_track_default_options(spt_track_options *o)
{
    o->undamped = 0;
    o->margin = 0.5;
    o->min_mac = 0.8;
    o->predictor_weight = 0.5;
    o->min_step = 1e-6;
    o->crossing_step = 1e-4;
    o->max_refine = 200;
    o->exhaustive_max = 6;
    spt_solve_default_options(&o->solve);
}

/* --------------------------------------------------------------- memory ---- */

/* Carve the arrays out of one block: complex ones first (their alignment).  Every array
 * is sized by len >= n. */
static int allocate(spt_tracker *t)
{
    size_t n = (size_t)t->len, nn = n * n, n1 = n + 1;
    size_t ncplx = 2 * (nn + 2 * n) + nn + 2 * n + 4 * nn + n;
    size_t ndbl = 2 * (3 * n) + 2 * n + n + n + 2 * nn + n + 3 * n1;
    size_t nint = 2 * n + 5 * n + 9 * n + 2 * n1;
    size_t bytes = ncplx * sizeof(cplx) + ndbl * sizeof(double) + nint * sizeof(int) + n1;
    char *b = calloc(1, bytes + 1);
    if (!b)
        return -1;
    t->block = b;
    cplx *c = (cplx *)b;
    for (int i = 0; i < 2; i++) {
        t->pt[i].Y = c, c += nn;
        t->pt[i].s = c, c += n;
        t->pt[i].ds = c, c += n;
    }
    t->X = c, c += nn;
    t->s = c, c += n;
    t->ds = c, c += n;
    t->Xo = c, c += nn;
    t->MY = c, c += nn;
    t->G = c, c += nn;
    t->P = c, c += nn;
    t->v = c, c += n;
    double *d = (double *)c;
    for (int i = 0; i < 2; i++) {
        t->pt[i].dq = d, d += n;
        t->pt[i].tmp = d, d += 2 * n;
    }
    t->q = d, d += n;
    t->dq = d, d += n;
    t->mac = d, d += n;
    t->rank_W = d, d += n;
    t->S = d, d += nn;
    t->cost = d, d += nn;
    t->score = d, d += n;
    t->hu = d, d += n1;
    t->hv = d, d += n1;
    t->minv = d, d += n1;
    int *k = (int *)d;
    for (int i = 0; i < 2; i++)
        t->pt[i].cluster = k, k += n;
    t->group = k, k += n;
    t->pos = k, k += n;
    t->clu = k, k += n;
    t->rank = k, k += n;
    t->flags = k, k += n;
    int **ints[] = {&t->perm, &t->lb, &t->rb, &t->nl, &t->nr,
                    &t->lowm, &t->xm, &t->cur, &t->best};
    for (size_t i = 0; i < sizeof ints / sizeof *ints; i++)
        *ints[i] = k, k += n;
    t->hp = k, k += n1;
    t->way = k, k += n1;
    t->used = (unsigned char *)k;
    return 0;
}

spt_tracker *spt_tracker_create(const spt_model *m)
{
    spt_data *w = m ? spt_data_create(m) : NULL;
    if (!w)
        return NULL;
    spt_tracker *t = calloc(1, sizeof *t);
    if (!t) {
        spt_data_free(w);
        return NULL;
    }
    t->m = m;
    t->n = w->nd;
    t->len = w->n;
    t->w = w;
    if (allocate(t)) {
        spt_data_free(w);
        free(t);
        return NULL;
    }
    spt_track_default_options(&t->o);
    spt_tracker_reset(t);
    return t;
}

void spt_tracker_free(spt_tracker *t)
{
    if (!t)
        return;
    spt_data_free(t->w);
    free(t->block);
    free(t);
}

int spt_tracker_set_options(spt_tracker *t, const spt_track_options *o)
{
    if (!t || !o)
        return SPT_EINVAL;
    if (!(o->margin >= 0) || !(o->min_mac >= 0 && o->min_mac <= 1) ||
        !(o->predictor_weight >= 0) || !(o->min_step > 0) ||
        !(o->crossing_step >= o->min_step) || o->max_refine < 0 || o->exhaustive_max < 0 ||
        o->exhaustive_max > 10)
        return SPT_EINVAL;
    t->o = *o;
    return SPT_OK;
}

void spt_tracker_reset(spt_tracker *t)
{
    if (!t)
        return;
    t->have = 0;
    t->points = t->refinements = 0;
    t->note[0] = '\0';
    for (int j = 0; j < t->n; j++) {
        t->pos[j] = j;
        t->flags[j] = 0;
        t->mac[j] = 1;
    }
}

/* ------------------------------------------------------- linear algebra ---- */

/* out = M v for a real n x n M and a complex v. */
static void mass_times(int n, const double *M, const cplx *v, cplx *out)
{
    for (int i = 0; i < n; i++)
        out[i] = 0;
    for (int k = 0; k < n; k++)
        for (int i = 0; i < n; i++)
            out[i] += M[i + (size_t)n * k] * v[k];
}

/* aᴴ b. */
static cplx dot(int n, const cplx *a, const cplx *b)
{
    cplx r = 0;
    for (int i = 0; i < n; i++)
        r += conj(a[i]) * b[i];
    return r;
}

/* M̂-orthonormalize the columns cols[0..r-1] of V (length and stride n) in that order (Gram-Schmidt
 * twice, for round-off), v scratch.  Returns the smallest ratio of a column's norm
 * after removing the earlier ones to its norm before: near 0 when they do not span r
 * dimensions. */
static double orthonormalize(int n, const double *M, cplx *V, const int *cols, int r, cplx *v)
{
    double worst = 1;
    for (int a = 0; a < r; a++) {
        cplx *x = &V[(size_t)n * cols[a]];
        mass_times(n, M, x, v);
        double before = sqrt(fmax(creal(dot(n, x, v)), 0));
        for (int pass = 0; pass < 2; pass++)
            for (int b = 0; b < a; b++) {
                cplx *y = &V[(size_t)n * cols[b]];
                mass_times(n, M, x, v);
                cplx c = dot(n, y, v);
                for (int i = 0; i < n; i++)
                    x[i] -= c * y[i];
            }
        mass_times(n, M, x, v);
        double after = sqrt(fmax(creal(dot(n, x, v)), 0));
        worst = fmin(worst, before > 0 ? after / before : 0);
        if (after > 0)
            for (int i = 0; i < n; i++)
                x[i] /= after;
    }
    return worst;
}

/* The members of the run of indices with key[i] == key0 (0-based indices into cols). */
static int members(int n, const int *key, int key0, int *cols)
{
    int r = 0;
    for (int i = 0; i < n; i++)
        if (key[i] == key0)
            cols[r++] = i;
    return r;
}

/* ---------------------------------------------------------------- points ---- */

/* The undamped modes' clusters: λ within cluster_tol · max(|λ|, Ω²) of the first. */
static void undamped_clusters(const spt_data *d, int *cluster)
{
    double scale = d->param[0] * d->param[0];
    for (int j = 0; j < d->nd; j++)
        scale = fmax(scale, fabs(d->lambda[j]));
    double tol = d->opts.cluster_tol * scale;
    for (int j0 = 0; j0 < d->nd;) {
        int r = 1;
        while (j0 + r < d->nd && d->lambda[j0 + r] - d->lambda[j0 + r - 1] <= tol)
            r++;
        for (int k = 0; k < r; k++)
            cluster[j0 + k] = j0;
        j0 += r;
    }
}

static int solved_here(const spt_data *d)
{
    return d->linearized && memcmp(d->q, d->q_lin, (size_t)d->n * sizeof *d->q) == 0;
}

/* The modes of d, sorted, with their slopes in Omega, into p.  SPT_EINVAL when d holds
 * no modes at its state. */
static int load_point(spt_tracker *t, point *p, spt_data *d)
{
    int n = t->n, len = t->len, omega = 0;
    size_t nn = (size_t)len * n;
    if (!solved_here(d) || (!t->o.undamped && !d->full.solved))
        return spti_data_fail(d, SPT_EINVAL, "mode tracking: no %s at the current state "
                              "(spt_equilibrium%s first)", t->o.undamped ? "modes" : "full modes",
                              t->o.undamped ? "" : ", then spt_full_modes");
    double *da = p->tmp, *db = p->tmp + n;
    int status;
    if (t->o.undamped) {
        for (size_t i = 0; i < nn; i++)
            p->Y[i] = d->phi[i];
        for (int k = 0; k < n; k++)
            p->s[k] = CMPLX(0, d->omega[k]);
        undamped_clusters(d, p->cluster);
        status = spt_sensitivity(d, 1, &omega, p->dq, NULL, da);
        for (int k = 0; k < n; k++)
            p->ds[k] = status ? CMPLX(NAN, NAN) : CMPLX(0, da[k]);
    } else {
        memcpy(p->Y, d->full.X, nn * sizeof *p->Y);
        memcpy(p->s, d->full.s, (size_t)n * sizeof *p->s);
        memcpy(p->cluster, d->full.cluster, (size_t)n * sizeof *p->cluster);
        /* a defective root's slope is NaN, the others valid */
        status = spt_full_sensitivity(d, 1, &omega, p->dq, da, db, NULL);
        int usable = status == SPT_OK || status == SPT_EDEFECTIVE;
        for (int k = 0; k < n; k++)
            p->ds[k] = usable ? CMPLX(da[k], db[k]) : CMPLX(NAN, NAN);
        status = usable ? SPT_OK : status;
    }
    if (status)
        memset(p->dq, 0, (size_t)len * sizeof *p->dq);
    for (int k = 0; k < len; k++)
        if (!isfinite(p->dq[k]))
            p->dq[k] = 0;
    p->W = d->param[0];
    p->M = d->kkt.m ? d->kkt.Mt : d->M;
    p->q = d->q;
    /* each cluster's shapes M̂-orthonormal: a basis of its span */
    for (int k = 0; k < n; k++) {
        if (p->cluster[k] != k || k + 1 >= n || p->cluster[k + 1] != k)
            continue;
        int r = members(n, p->cluster, k, t->cur);
        orthonormalize(len, p->M, p->Y, t->cur, r, t->v);
    }
    return SPT_OK;
}

/* ------------------------------------------------------------ assignment ---- */

/* Exhaustive: every permutation, depth first, pruned by the best total so far. */
static void search(spt_tracker *t, int j, double sum, double *best)
{
    int n = t->n;
    if (sum >= *best)
        return;
    if (j == n) {
        *best = sum;
        memcpy(t->best, t->cur, (size_t)n * sizeof *t->best);
        return;
    }
    for (int k = 0; k < n; k++) {
        if (t->used[k])
            continue;
        t->used[k] = 1;
        t->cur[j] = k;
        search(t, j + 1, sum + t->cost[j + (size_t)n * k], best);
        t->used[k] = 0;
    }
}

/* The Hungarian algorithm (Kuhn-Munkres with potentials, O(n³)); rows are tracked modes,
 * columns sorted ones, 1-based inside. */
static void hungarian(spt_tracker *t)
{
    int n = t->n;
    double *u = t->hu, *v = t->hv, *minv = t->minv;
    int *p = t->hp, *way = t->way;
    for (int i = 0; i <= n; i++)
        u[i] = v[i] = 0, p[i] = way[i] = 0;
    for (int i = 1; i <= n; i++) {
        p[0] = i;
        int j0 = 0;
        for (int j = 0; j <= n; j++)
            minv[j] = INFINITY, t->used[j] = 0;
        do {
            t->used[j0] = 1;
            int i0 = p[j0], j1 = 0;
            double delta = INFINITY;
            for (int j = 1; j <= n; j++) {
                if (t->used[j])
                    continue;
                double cur = t->cost[(i0 - 1) + (size_t)n * (j - 1)] - u[i0] - v[j];
                if (cur < minv[j])
                    minv[j] = cur, way[j] = j0;
                if (minv[j] < delta)
                    delta = minv[j], j1 = j;
            }
            for (int j = 0; j <= n; j++) {
                if (t->used[j])
                    u[p[j]] += delta, v[j] -= delta;
                else
                    minv[j] -= delta;
            }
            j0 = j1;
        } while (p[j0] != 0);
        do {
            int j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
        } while (j0);
    }
    for (int j = 1; j <= n; j++)
        t->perm[p[j] - 1] = j - 1;
}

/* The cheapest assignment of t->cost into t->perm. */
static void assign(spt_tracker *t)
{
    int n = t->n;
    if (n <= t->o.exhaustive_max) {
        double best = INFINITY;
        memset(t->used, 0, (size_t)n + 1);
        search(t, 0, 0, &best);
        memcpy(t->perm, t->best, (size_t)n * sizeof *t->perm);
    } else {
        hungarian(t);
    }
}

/* ------------------------------------------------------------------ match ---- */

/* The prediction's miss of root k for tracked mode j, and the nearest miss. */
static double miss(const spt_tracker *t, const point *R, int j, int k, double h)
{
    cplx pred = t->s[j];
    if (isfinite(creal(t->ds[j])) && isfinite(cimag(t->ds[j])))
        pred += h * t->ds[j];
    return cabs(R->s[k] - pred);
}

/* Shapes: the previous ones M̂-normalized in R's M̂ (a group orthonormalized), and
 * G = Xoᴴ M̂ Y; then the (subspace) MAC of every pair into t->S by blocks. */
static void shapes(spt_tracker *t, const point *R)
{
    int n = t->n, len = t->len;
    size_t nn = (size_t)n * n;
    memcpy(t->Xo, t->X, (size_t)len * n * sizeof *t->Xo);
    for (int j = 0; j < n; j++) {
        t->lb[j] = t->group[j] >= 0 ? t->group[j] : j;
        t->rb[j] = R->cluster[j];
        t->nl[j] = t->nr[j] = 0;
    }
    for (int j = 0; j < n; j++)
        t->nl[t->lb[j]]++, t->nr[t->rb[j]]++;
    for (int j = 0; j < n; j++) {
        if (t->lb[j] != j)
            continue;
        int r = members(n, t->lb, j, t->cur);
        orthonormalize(len, R->M, t->Xo, t->cur, r, t->v);
    }
    for (int k = 0; k < n; k++)
        mass_times(len, R->M, &R->Y[(size_t)len * k], &t->MY[(size_t)len * k]);
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            t->G[j + (size_t)n * k] =
                dot(len, &t->Xo[(size_t)len * j], &t->MY[(size_t)len * k]);
    memset(t->S, 0, nn * sizeof *t->S);
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++) {
            double g = cabs(t->G[j + (size_t)n * k]);
            t->S[t->lb[j] + (size_t)n * t->rb[k]] += g * g;
        }
}

static double mac_of(const spt_tracker *t, int j, int k)
{
    int a = t->lb[j], b = t->rb[k], r = t->nl[a] < t->nr[b] ? t->nl[a] : t->nr[b];
    return fmin(t->S[a + (size_t)t->n * b] / r, 1);
}

/* Within each cluster of R the tracked modes take its sorted places in the order of
 * their previous slopes (then of their previous places). */
static void order_clusters(spt_tracker *t, const point *R)
{
    int n = t->n;
    for (int k0 = 0; k0 < n; k0++) {
        if (R->cluster[k0] != k0 || t->nr[k0] < 2)
            continue;
        int r = 0;
        for (int j = 0; j < n; j++)
            if (R->cluster[t->perm[j]] == k0)
                t->cur[r++] = j;
        for (int a = 1; a < r; a++) /* insertion sort of the r tracked modes */
            for (int b = a; b > 0; b--) {
                int x = t->cur[b - 1], y = t->cur[b];
                double sx = cimag(t->ds[x]), sy = cimag(t->ds[y]);
                int later = isfinite(sx) && isfinite(sy) && sx != sy ? sx > sy
                                                                    : t->pos[x] > t->pos[y];
                if (!later)
                    break;
                t->cur[b - 1] = y, t->cur[b] = x;
            }
        for (int a = 0; a < r; a++)
            t->perm[t->cur[a]] = k0 + a;
    }
}

/* Match the previous point to R: the assignment into t->perm, the matched MAC into
 * t->score, the modes in a swap cheaper than the margin marked in t->lowm.  Returns the
 * smallest cost of a swap; *crossing: the sorted places of two modes (in different
 * clusters at both points) changed, those modes marked in t->xm. */
static double match(spt_tracker *t, const point *R, int *crossing)
{
    int n = t->n;
    double h = R->W - t->W, w = t->o.predictor_weight;
    shapes(t, R);
    for (int j = 0; j < n; j++) {
        double best = INFINITY;
        for (int k = 0; k < n; k++)
            best = fmin(best, miss(t, R, j, k, h));
        for (int k = 0; k < n; k++) {
            double dl = miss(t, R, j, k, h);
            double rho = dl + best > 0 ? (dl - best) / (dl + best) : 0;
            if (!isfinite(rho))
                rho = 0;
            double c = (1 - mac_of(t, j, k)) + w * rho;
            t->cost[j + (size_t)n * k] = isfinite(c) ? c : 2 + w; /* never a match */
        }
    }
    assign(t);
    order_clusters(t, R);
    double margin = INFINITY;
    *crossing = 0;
    t->worst = 1;
    for (int j = 0; j < n; j++) {
        t->score[j] = mac_of(t, j, t->perm[j]);
        t->lowm[j] = !(t->score[j] >= t->o.min_mac);
        t->worst = fmin(t->worst, t->score[j]);
        t->xm[j] = 0;
    }
    for (int j = 0; j < n; j++)
        for (int i = j + 1; i < n; i++) {
            int kj = t->perm[j], ki = t->perm[i];
            if (R->cluster[kj] == R->cluster[ki])
                continue;
            const double *c = t->cost;
            double swap = c[j + (size_t)n * ki] + c[i + (size_t)n * kj] - c[j + (size_t)n * kj] -
                          c[i + (size_t)n * ki];
            margin = fmin(margin, swap);
            if (!(swap >= t->o.margin))
                t->lowm[i] = t->lowm[j] = 1;
            if (t->clu[i] != t->clu[j] && (t->pos[i] < t->pos[j]) != (ki < kj))
                *crossing = t->xm[i] = t->xm[j] = 1;
            /* through a point where the two were one cluster (a crossing met exactly):
             * marked, and nothing to refine */
            if (t->clu[i] == t->clu[j] && t->rank[i] >= 0 && t->rank[j] >= 0 &&
                t->rank_W[i] == t->rank_W[j] && (t->rank[i] < t->rank[j]) != (ki < kj))
                t->xm[i] = t->xm[j] = 1;
        }
    return margin;
}

/* -------------------------------------------------------------- accept ---- */

/* The shapes carried into R's cluster k0 (size r >= 2) for the tracked modes that go
 * there: the previous shapes projected onto its span and orthonormalized, if they are
 * each known (no group) and span it; else the cluster's basis, as a group. */
static void carry_cluster(spt_tracker *t, const point *R, int k0, int r, cplx *X)
{
    int n = t->n, len = t->len, *T = t->cur, m = 0, known = 1;
    for (int a = 0; a < r; a++)
        for (int j = 0; j < n; j++)
            if (t->perm[j] == k0 + a)
                T[m++] = j;
    for (int a = 0; a < r; a++)
        known &= t->group[T[a]] < 0 && t->score[T[a]] >= 0.5;
    if (known) {
        for (int a = 0; a < r; a++) {
            cplx *x = &X[(size_t)len * T[a]];
            for (int i = 0; i < len; i++)
                x[i] = 0;
            for (int b = 0; b < r; b++) {
                cplx c = conj(t->G[T[a] + (size_t)n * (k0 + b)]);
                const cplx *y = &R->Y[(size_t)len * (k0 + b)];
                for (int i = 0; i < len; i++)
                    x[i] += c * y[i];
            }
        }
        known = orthonormalize(len, R->M, X, T, r, t->v) >= 0.5;
    }
    int first = T[0];
    for (int a = 0; a < r; a++)
        first = T[a] < first ? T[a] : first;
    for (int a = 0; a < r; a++) {
        int j = T[a];
        if (!known)
            memcpy(&X[(size_t)len * j], &R->Y[(size_t)len * (k0 + a)], (size_t)len * sizeof *X);
        t->group[j] = known ? -1 : first;
    }
}

/* R becomes the previous point, its modes in the order of t->perm. */
static void accept(spt_tracker *t, const point *R, int ambiguous)
{
    int n = t->n, len = t->len;
    cplx *X = t->P; /* the new shapes, built beside the old ones */
    for (int j = 0; j < n; j++) {
        int k = t->perm[j];
        if (t->nr[R->cluster[k]] < 2) {
            memcpy(&X[(size_t)len * j], &R->Y[(size_t)len * k], (size_t)len * sizeof *X);
            t->group[j] = -1;
        }
    }
    for (int k0 = 0; k0 < n; k0++)
        if (R->cluster[k0] == k0 && t->nr[k0] >= 2)
            carry_cluster(t, R, k0, t->nr[k0], X);
    memcpy(t->X, X, (size_t)len * n * sizeof *X);
    for (int j = 0; j < n; j++) {
        int k = t->perm[j];
        t->pos[j] = k;
        t->clu[j] = R->cluster[k];
        if (t->nr[R->cluster[k]] < 2)
            t->rank[j] = k, t->rank_W[j] = R->W;
        t->s[j] = R->s[k];
        t->ds[j] = R->ds[k];
        t->mac[j] = fmin(t->mac[j], t->score[j]);
        if (ambiguous && t->lowm[j])
            t->flags[j] |= SPT_TRACK_AMBIGUOUS;
    }
    t->W = R->W;
    memcpy(t->q, R->q, (size_t)t->len * sizeof *t->q);
    memcpy(t->dq, R->dq, (size_t)t->len * sizeof *t->dq);
}

/* The first point: modes in sorted order; a cluster's shapes known up to its span. */
static void first_point(spt_tracker *t, const point *R)
{
    int n = t->n;
    memcpy(t->X, R->Y, (size_t)t->len * n * sizeof *t->X);
    for (int j = 0; j < n; j++) {
        int k0 = R->cluster[j];
        int repeated = k0 != j || (j + 1 < n && R->cluster[j + 1] == j);
        t->group[j] = repeated ? k0 : -1;
        t->pos[j] = j;
        t->clu[j] = k0;
        t->rank[j] = repeated ? -1 : j;
        t->rank_W[j] = R->W;
        t->s[j] = R->s[j];
        t->ds[j] = R->ds[j];
        t->flags[j] = repeated ? SPT_TRACK_REPEATED : 0;
        t->mac[j] = 1;
    }
    t->W = R->W;
    memcpy(t->q, R->q, (size_t)t->len * sizeof *t->q);
    memcpy(t->dq, R->dq, (size_t)t->len * sizeof *t->dq);
}

/* ------------------------------------------------------------ midpoints ---- */

static void note(spt_tracker *t, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void note(spt_tracker *t, const char *fmt, ...)
{
    if (t->note[0])
        return; /* the first reason of a step is the one kept */
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(t->note, sizeof t->note, fmt, ap);
    va_end(ap);
}

/* Solve the midpoint at speed W into t->pt[1], from the previous point's q moved along
 * its dq* / dΩ, with d's other parameter values. */
static int solve_mid(spt_tracker *t, const spt_data *d, double W)
{
    spt_data *w = t->w;
    spt_data_copy_state(w, d);
    for (int i = 0; i < t->len; i++)
        w->q[i] = t->q[i] + (W - t->W) * t->dq[i];
    spt_set_omega(w, W);
    spt_solve_options s = t->o.solve;
    s.check_steady = 0;
    int status = spt_equilibrium(w, &s);
    if (!status && !t->o.undamped)
        status = spt_full_modes(w);
    if (!status)
        status = load_point(t, &t->pt[1], w);
    if (status)
        note(t, "the midpoint at Omega = %.17g could not be solved: %.300s", W,
             spt_data_error(w));
    return status;
}

/* ---------------------------------------------------------------- step ---- */

int spt_tracker_step(spt_tracker *t, spt_data *d)
{
    if (!t || !d)
        return SPT_EINVAL;
    if (d->m != t->m)
        return spti_data_fail(d, SPT_EINVAL, "mode tracking: a workspace of another model");
    int status = load_point(t, &t->pt[0], d);
    if (status)
        return status;
    int n = t->n;
    t->refinements = 0;
    t->note[0] = '\0';
    for (int j = 0; j < n; j++)
        t->flags[j] = 0, t->mac[j] = 1;
    if (!t->have) {
        first_point(t, &t->pt[0]);
        t->have = 1;
        t->points = 1;
        return SPT_OK;
    }
    double stack[STACK];
    int top = 0;
    stack[0] = t->pt[0].W;
    const point *R = &t->pt[0];
    for (;;) {
        int crossing;
        double h = R->W - t->W, margin = match(t, R, &crossing);
        int ambiguous = !(margin >= t->o.margin) || !(t->worst >= t->o.min_mac);
        int refine = (ambiguous && fabs(h) > 2 * t->o.min_step) ||
                     (crossing && fabs(h) > t->o.crossing_step);
        if (refine && t->refinements < t->o.max_refine && top + 1 < STACK) {
            double Wm = t->W + h / 2;
            t->refinements++;
            if (solve_mid(t, d, Wm) == SPT_OK) {
                stack[++top] = Wm;
                R = &t->pt[1];
                continue;
            }
        } else if (ambiguous) {
            note(t, "an ambiguous match between Omega = %.17g and %.17g (the cheapest swap "
                 "costs %.3g, the margin is %.3g; the lowest MAC is %.3g, min_mac %.3g)%s",
                 t->W, R->W, margin, t->o.margin, t->worst, t->o.min_mac,
                 refine ? ": no more refinements" : "");
        }
        for (int j = 0; j < n; j++)
            if (t->xm[j])
                t->flags[j] |= SPT_TRACK_CROSSED;
        accept(t, R, ambiguous);
        if (top == 0)
            break; /* the caller's point */
        /* the next pending speed: the caller's point, or a midpoint solved again from
         * here (one that cannot be is skipped) */
        for (top--; top > 0 && solve_mid(t, d, stack[top]) != SPT_OK; top--)
            ;
        R = top == 0 ? &t->pt[0] : &t->pt[1];
    }
    for (int j = 0; j < n; j++)
        if (t->nr[t->clu[j]] >= 2)
            t->flags[j] |= SPT_TRACK_REPEATED;
    t->points++;
    return SPT_OK;
}

/* ------------------------------------------------------------- accessors ---- */

const int *spt_tracker_perm(const spt_tracker *t) { return t ? t->pos : NULL; }
int spt_tracker_refinements(const spt_tracker *t) { return t ? t->refinements : 0; }
int spt_tracker_points(const spt_tracker *t) { return t ? t->points : 0; }
const char *spt_tracker_error(const spt_tracker *t) { return t ? t->note : "no tracker"; }

int spt_tracker_flags(const spt_tracker *t, int j)
{
    return t && j >= 0 && j < t->n ? t->flags[j] : 0;
}

double spt_tracker_mac(const spt_tracker *t, int j)
{
    return t && j >= 0 && j < t->n ? t->mac[j] : NAN;
}

int spt_tracker_apply(const spt_tracker *t, int ncol, const double *sorted, double *tracked)
{
    if (!t || ncol < 0 || (ncol > 0 && (!sorted || !tracked)))
        return SPT_EINVAL;
    size_t n = (size_t)t->n;
    for (int c = 0; c < ncol; c++)
        for (size_t j = 0; j < n; j++)
            tracked[j + n * c] = sorted[(size_t)t->pos[j] + n * c];
    return SPT_OK;
}
