/* The expression tape evaluated in any number type (include-template, instantiated by
 * src/model/tape.h through ad/instantiate.h; TAPE_IMPL gives the definitions in
 * src/model/tape.c).  Operands precede the nodes that use them, so one forward sweep
 * over the first nnodes nodes evaluates every expression among them: double for the
 * values, dual and hyper-dual numbers for their derivatives. */
#define TAPE_CAT_(a, b) a##_##b
#define TAPE_CAT(a, b) TAPE_CAT_(a, b)
#define TAPE_FN(name) TAPE_CAT(name, SUFFIX)

/* tape[i] for i < nnodes (at most m->nnodes) from the parameter values param. */
void TAPE_FN(spti_tape)(const spt_model *m, int nnodes, const NUM *param, NUM *tape);
/* Nodes lo..hi-1 only, into tape[0 .. hi-lo-1] (one expression's own span, so that a
 * value costs its own nodes, not the whole tape before it); a node with an operand
 * below lo gets NaN (no node depending on lo alone needs it). */
void TAPE_FN(spti_tape_span)(const spt_model *m, const NUM *param, int lo, int hi, NUM *tape);

#ifdef TAPE_IMPL
void TAPE_FN(spti_tape_span)(const spt_model *m, const NUM *param, int lo, int hi, NUM *tape)
{
    for (int i = lo; i < hi; i++) {
        const expr_node *nd = &m->nodes[i];
        NUM a, b, *out = &tape[i - lo];
        if ((nd->kind == NODE_UNARY || nd->kind == NODE_BINARY) &&
            (nd->a < lo || (nd->kind == NODE_BINARY && nd->b < lo))) {
            *out = NUM_CONST(NAN);
            continue;
        }
        switch (nd->kind) {
        case NODE_CONST:
            *out = NUM_CONST(nd->value);
            break;
        case NODE_PARAM:
            *out = param[nd->a];
            break;
        case NODE_UNARY:
            a = tape[nd->a - lo];
            switch (nd->op) {
            case SPT_OP_SIN: *out = ad_sin(a); break;
            case SPT_OP_COS: *out = ad_cos(a); break;
            case SPT_OP_TAN: *out = ad_tan(a); break;
            case SPT_OP_SQRT: *out = ad_sqrt(a); break;
            case SPT_OP_EXP: *out = ad_exp(a); break;
            case SPT_OP_LOG: *out = ad_log(a); break;
            case SPT_OP_ABS: *out = ad_abs(a); break;
            default: *out = ad_neg(a); break;
            }
            break;
        case NODE_BINARY:
            a = tape[nd->a - lo];
            b = tape[nd->b - lo];
            switch (nd->op) {
            case SPT_OP_ADD: *out = ad_add(a, b); break;
            case SPT_OP_SUB: *out = ad_sub(a, b); break;
            case SPT_OP_MUL: *out = ad_mul(a, b); break;
            case SPT_OP_DIV: *out = ad_div(a, b); break;
            case SPT_OP_POW: *out = ad_pow(a, b); break;
            default: *out = ad_atan2(a, b); break;
            }
            break;
        }
    }
}

void TAPE_FN(spti_tape)(const spt_model *m, int nnodes, const NUM *param, NUM *tape)
{
    TAPE_FN(spti_tape_span)(m, param, 0, nnodes, tape);
}
#endif /* TAPE_IMPL */

#undef TAPE_FN
#undef TAPE_CAT
#undef TAPE_CAT_
