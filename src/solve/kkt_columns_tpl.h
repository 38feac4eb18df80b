/* The closed loops' matrices W columns a pass (DESIGN Sec. 9): Φ_q from the kinematics and
 * H = ∂G/∂q, G = F + Φ_qᵀ μ with μ fixed, from the inverse dynamics, written once for the
 * dual types of every width (included by src/solve/kkt.c once per width).  The includer
 * defines
 *   COL_SUFFIX       the number type's suffix: dual, dual2 or dual4 (1, 2 or 4 tangents)
 *   COL_NUM          the number type
 *   COL_CONST        its constructor of a constant
 *   COL_LANE(x, l)   tangent l of x
 *   COL_PARAMS, COL_STATE  the workspace's constant parameters and scratch of that type
 *   COL_PHI, COL_MU  the loop workspace's m numbers of that type for Φ and μ
 * Each lane is, bit for bit, a scalar dual pass seeded along its coordinate.  No include
 * guard. */
#define COL_CAT_(a, b) a##_##b
#define COL_CAT(a, b) COL_CAT_(a, b)

/* The state at q, lane l seeded along free coordinate k0 + l (l < w). */
static COL_CAT(state, COL_SUFFIX) *COL_CAT(seeded_state, COL_SUFFIX)(spt_data *d,
                                                                      const double *q, int k0,
                                                                      int w)
{
    const spt_model *m = d->m;
    COL_CAT(state, COL_SUFFIX) *s = &d->COL_STATE;
    COL_CAT(spti_mech_load, COL_SUFFIX)(m, &d->COL_PARAMS, q, d->pres_value, s);
    for (int l = 0; l < w; l++)
        COL_LANE(s->q[coord_of_free(m, k0 + l)], l) = 1.0;
    return s;
}

/* Columns k0 .. k0 + w - 1 of Φ_q (m x n) at q; phi (if not NULL) gets Φ. */
static void COL_CAT(phi_columns, COL_SUFFIX)(spt_data *d, const double *q, int k0, int w,
                                             double *phi, double *J)
{
    const spt_model *m = d->m;
    int mc = d->kkt.m;
    COL_CAT(state, COL_SUFFIX) *s = COL_CAT(seeded_state, COL_SUFFIX)(d, q, k0, w);
    COL_NUM *out = d->kkt.COL_PHI;
    COL_CAT(spti_mech_positions, COL_SUFFIX)(m, &d->COL_PARAMS, s->q, s->fr);
    COL_CAT(spti_mech_constraints, COL_SUFFIX)(m, &d->COL_PARAMS, s->fr, out);
    for (int i = 0; i < mc; i++) {
        for (int l = 0; l < w; l++)
            J[i + (size_t)mc * (k0 + l)] = COL_LANE(out[i], l);
        if (phi)
            phi[i] = out[i].v;
    }
}

/* Columns k0 .. k0 + w - 1 of H (n x n) at q with μ fixed; G (if not NULL) gets G. */
static void COL_CAT(G_columns, COL_SUFFIX)(spt_data *d, const double *q, const double *mu,
                                           int k0, int w, double *G, double *H)
{
    const spt_model *m = d->m;
    int n = d->n;
    COL_CAT(state, COL_SUFFIX) *s = COL_CAT(seeded_state, COL_SUFFIX)(d, q, k0, w);
    COL_NUM *muv = d->kkt.COL_MU;
    for (int i = 0; i < d->kkt.m; i++)
        muv[i] = COL_CONST(mu[i]);
    COL_CAT(spti_mech_inverse, COL_SUFFIX)(m, &d->COL_PARAMS, s->q, s->qd, s->qdd, 0, s->fr,
                                           s->tau);
    COL_CAT(spti_mech_constraint_forces, COL_SUFFIX)(m, &d->COL_PARAMS, s->fr, muv, s->tau);
    for (int i = 0; i < n; i++) {
        int c = coord_of_free(m, i);
        for (int l = 0; l < w; l++)
            H[i + (size_t)n * (k0 + l)] = COL_LANE(s->tau[c], l);
        if (G)
            G[i] = s->tau[c].v;
    }
}

#undef COL_CAT
#undef COL_CAT_
