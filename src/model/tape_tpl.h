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

#ifdef TAPE_IMPL
void TAPE_FN(spti_tape)(const spt_model *m, int nnodes, const NUM *param, NUM *tape)
{
    for (int i = 0; i < nnodes; i++) {
        const expr_node *nd = &m->nodes[i];
        NUM a, b;
        switch (nd->kind) {
        case NODE_CONST:
            tape[i] = NUM_CONST(nd->value);
            break;
        case NODE_PARAM:
            tape[i] = param[nd->a];
            break;
        case NODE_UNARY:
            a = tape[nd->a];
            switch (nd->op) {
            case SPT_OP_SIN: tape[i] = ad_sin(a); break;
            case SPT_OP_COS: tape[i] = ad_cos(a); break;
            case SPT_OP_TAN: tape[i] = ad_tan(a); break;
            case SPT_OP_SQRT: tape[i] = ad_sqrt(a); break;
            case SPT_OP_EXP: tape[i] = ad_exp(a); break;
            case SPT_OP_LOG: tape[i] = ad_log(a); break;
            case SPT_OP_ABS: tape[i] = ad_abs(a); break;
            default: tape[i] = ad_neg(a); break;
            }
            break;
        case NODE_BINARY:
            a = tape[nd->a];
            b = tape[nd->b];
            switch (nd->op) {
            case SPT_OP_ADD: tape[i] = ad_add(a, b); break;
            case SPT_OP_SUB: tape[i] = ad_sub(a, b); break;
            case SPT_OP_MUL: tape[i] = ad_mul(a, b); break;
            case SPT_OP_DIV: tape[i] = ad_div(a, b); break;
            case SPT_OP_POW: tape[i] = ad_pow(a, b); break;
            default: tape[i] = ad_atan2(a, b); break;
            }
            break;
        }
    }
}
#endif /* TAPE_IMPL */

#undef TAPE_FN
#undef TAPE_CAT
#undef TAPE_CAT_
