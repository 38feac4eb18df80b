/* One pass of the inverse dynamics for W columns of K̂ = ∂F/∂q_R or Ĉ = ∂F/∂q̇_R,
 * written once for the dual types of every width (included by src/solve/evaluate.c once
 * per width).  The includer defines
 *   COL_SUFFIX    the number type's suffix: dual, dual2 or dual4 (1, 2 or 4 tangents)
 *   COL_LANE(x, l)  tangent l of x
 *   COL_PARAMS, COL_STATE  the workspace's constant parameters and scratch of that type
 * No include guard. */
#define COL_CAT_(a, b) a##_##b
#define COL_CAT(a, b) COL_CAT_(a, b)

/* Columns k0 .. k0 + w - 1 (w at most the type's tangents) of X (n x n) at q: ∂F/∂q
 * (rate 0) or ∂F/∂q̇ (rate 1), lane l seeded along coordinate k0 + l; F (if not NULL)
 * gets the residual. */
static void COL_CAT(columns, COL_SUFFIX)(spt_data *d, const double *q, int rate, int k0, int w,
                                         double *F, double *X)
{
    const spt_model *m = d->m;
    int n = d->n;
    COL_CAT(state, COL_SUFFIX) *s = &d->COL_STATE;
    COL_CAT(spti_mech_load, COL_SUFFIX)(m, &d->COL_PARAMS, q, d->pres_value, s);
    for (int l = 0; l < w; l++)
        COL_LANE((rate ? s->qd : s->q)[coord_of_free(m, k0 + l)], l) = 1.0;
    COL_CAT(spti_mech_inverse, COL_SUFFIX)(m, &d->COL_PARAMS, s->q, s->qd, s->qdd, 0, s->fr,
                                           s->tau);
    for (int i = 0; i < n; i++) {
        int c = coord_of_free(m, i);
        for (int l = 0; l < w; l++)
            X[i + (size_t)n * (k0 + l)] = COL_LANE(s->tau[c], l);
        if (F)
            F[i] = s->tau[c].v;
    }
}

#undef COL_CAT
#undef COL_CAT_
