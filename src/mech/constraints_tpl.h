/* Loop-closure constraints (DESIGN Sec. 9), written once for every number type.
 *
 * Included by mechanics_tpl.h inside its instantiation (NUM, SUFFIX, NUM_CONST, FN and
 * its vector helpers are defined there), so that Φ, its Jacobian Φ_q, Φ_qq·μ and their
 * parameter derivatives all come from the AD types, as F and K̂ do.
 *
 *   positions    the forward kinematics of q alone (frames R, o, s)
 *   constraints  Φ(q): per loop the world positions p_A - p_B of its two points
 *                (3 equations) and, for a hinge, u_A·a_B and v_A·a_B (2 more), where
 *                a_B is the axis fixed in `to` and u_A, v_A span the plane normal to the
 *                axis fixed in `body`: zero when the axes are parallel
 *   forces       Φ_qᵀ μ added to the joint forces: the generalized forces of the point
 *                force μ at p_A (and -μ at p_B) and of the moment t = μ₄ u_A×a_B +
 *                μ₅ v_A×a_B on body (-t on to), projected on each joint of the two
 *                chains to the ground.  G = F + Φ_qᵀ μ is the KKT residual, and one dual
 *                pass of it is a column of H = ∂F/∂q + Σ μ_k ∂²Φ_k/∂q², the μ term
 *                included, without a second derivative of Φ. */

void FN(spti_mech_positions)(const spt_model *m, const FN(params) *p, const NUM *q,
                             FN(frame) *fr);
void FN(spti_mech_constraints)(const spt_model *m, const FN(params) *p, const FN(frame) *fr,
                               NUM *phi);
void FN(spti_mech_constraint_forces)(const spt_model *m, const FN(params) *p,
                                     const FN(frame) *fr, const NUM *mu, NUM *tau);

#ifdef MECH_IMPL

void FN(spti_mech_positions)(const spt_model *m, const FN(params) *p, const NUM *q,
                             FN(frame) *fr)
{
    NUM zero[3] = {NUM_CONST(0), NUM_CONST(0), NUM_CONST(0)};
    FN(forward)(m, p, q, NULL, NULL, zero, fr);
}

/* The world position of the point at (local) in the frame of body b (0: the ground). */
static void FN(point_of)(const FN(frame) *f, const NUM *local, NUM *w)
{
    FN(matvec)(f->R, local, w);
    for (int k = 0; k < 3; k++)
        w[k] = ad_add(w[k], f->o[k]);
}

/* A loop's geometry in the world: its two points and, for a hinge, u_A, v_A (normal to
 * body's axis) and a_B (to's axis), all unit. */
typedef struct {
    NUM pa[3], pb[3], u[3], v[3], ab[3];
} FN(loop_pose);

static void FN(loop_pose_of)(const FN(params) *p, const FN(frame) *fr, const spt_loop *l,
                             FN(loop_pose) *x)
{
    const NUM *t = p->tape;
    NUM a[3] = {t[l->at[0]], t[l->at[1]], t[l->at[2]]};
    NUM b[3] = {t[l->to_at[0]], t[l->to_at[1]], t[l->to_at[2]]};
    FN(point_of)(&fr[l->body], a, x->pa);
    FN(point_of)(&fr[l->to], b, x->pb);
    if (l->type != SPT_LOOP_HINGE)
        return;
    NUM aa[3] = {t[l->axis[0]], t[l->axis[1]], t[l->axis[2]]};
    NUM ab[3] = {t[l->to_axis[0]], t[l->to_axis[1]], t[l->to_axis[2]]};
    FN(normalize)(aa);
    FN(normalize)(ab);
    /* u = e x a normalised, e the coordinate axis least along a (chosen on the values, so
     * that the choice is a constant of every derivative), v = a x u */
    int e = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(ad_value(aa[k])) < fabs(ad_value(aa[e])))
            e = k;
    NUM ek[3] = {NUM_CONST(e == 0), NUM_CONST(e == 1), NUM_CONST(e == 2)};
    NUM u[3], v[3];
    FN(cross)(ek, aa, u);
    FN(normalize)(u);
    FN(cross)(aa, u, v);
    FN(matvec)(fr[l->body].R, u, x->u);
    FN(matvec)(fr[l->body].R, v, x->v);
    FN(matvec)(fr[l->to].R, ab, x->ab);
}

void FN(spti_mech_constraints)(const spt_model *m, const FN(params) *p, const FN(frame) *fr,
                               NUM *phi)
{
    for (int i = 0; i < m->nloop; i++) {
        const spt_loop *l = &m->loops[i].def;
        NUM *out = &phi[m->loops[i].row];
        FN(loop_pose) x;
        FN(loop_pose_of)(p, fr, l, &x);
        for (int k = 0; k < 3; k++)
            out[k] = ad_sub(x.pa[k], x.pb[k]);
        if (l->type == SPT_LOOP_HINGE) {
            out[3] = FN(dot)(x.u, x.ab);
            out[4] = FN(dot)(x.v, x.ab);
        }
    }
}

/* tau[c] += sign (generalized force of the force f at the point pt and the moment t)
 * for every joint from body b to the ground (f, t NULL: none). */
static void FN(chain_forces)(const spt_model *m, const FN(frame) *fr, int b, double sign,
                             const NUM *pt, const NUM *f, const NUM *t, NUM *tau)
{
    for (; b > 0; b = m->bodies[b].joint.parent) {
        const body_info *bi = &m->bodies[b];
        int c = bi->coord;
        if (c < 0)
            continue;
        const FN(frame) *g = &fr[b];
        NUM gen = NUM_CONST(0);
        if (bi->joint.type == SPT_PRISMATIC) {
            if (f)
                gen = FN(dot)(g->s, f);
        } else {
            NUM r[3], rxf[3];
            if (f) {
                for (int k = 0; k < 3; k++)
                    r[k] = ad_sub(pt[k], g->o[k]);
                FN(cross)(r, f, rxf);
                gen = FN(dot)(g->s, rxf);
            }
            if (t)
                gen = ad_add(gen, FN(dot)(g->s, t));
        }
        tau[c] = ad_add(tau[c], ad_mul_real(gen, sign));
    }
}

void FN(spti_mech_constraint_forces)(const spt_model *m, const FN(params) *p,
                                     const FN(frame) *fr, const NUM *mu, NUM *tau)
{
    for (int i = 0; i < m->nloop; i++) {
        const spt_loop *l = &m->loops[i].def;
        const NUM *mi = &mu[m->loops[i].row];
        FN(loop_pose) x;
        FN(loop_pose_of)(p, fr, l, &x);
        /* Φ = p_A - p_B: ∂(μ·Φ)/∂q is J_Aᵀμ - J_Bᵀμ */
        FN(chain_forces)(m, fr, l->body, 1.0, x.pa, mi, NULL, tau);
        FN(chain_forces)(m, fr, l->to, -1.0, x.pb, mi, NULL, tau);
        if (l->type == SPT_LOOP_HINGE) {
            /* δ(u_A·a_B) = δθ_A·(u_A × a_B) - δθ_B·(u_A × a_B) */
            NUM ua[3], va[3], t[3];
            FN(cross)(x.u, x.ab, ua);
            FN(cross)(x.v, x.ab, va);
            for (int k = 0; k < 3; k++)
                t[k] = ad_add(ad_mul(mi[3], ua[k]), ad_mul(mi[4], va[k]));
            FN(chain_forces)(m, fr, l->body, 1.0, NULL, NULL, t, tau);
            FN(chain_forces)(m, fr, l->to, -1.0, NULL, NULL, t, tau);
        }
    }
}

#endif /* MECH_IMPL */
