/* spintol check MODEL: parse, validate, and show what the program understood. */
#include <stdio.h>
#include <stdlib.h>

#include "src/cli/cli.h"

static const char help[] =
    "usage: spintol check MODEL\n"
    "\n"
    "Parse and validate a model file; print the body tree with its joints, the free and\n"
    "prescribed joints, the parameters and the tolerances; with closed loops, the loops,\n"
    "their constraint equations, the equations' rank at the initial configuration (closed\n"
    "from the joints' initial values) and the degrees of freedom left.  A malformed model gets\n"
    "FILE:LINE:COL: message on stderr and exit status 2; so does a model with no steady\n"
    "state (F, M^, K^ or C^ depending on the angle of a prescribed joint, tested at\n"
    "Omega = 1 rad/s, the nominal parameters and the initial values).\n"
    "\n"
    "options:\n"
    "  -h, --help   this text\n";

static const char *kind_text(spt_joint_type t)
{
    return t == SPT_REVOLUTE ? "revolute" : t == SPT_PRISMATIC ? "prismatic" : "fixed";
}

/* The joint's role: "free q1", "prescribed", or "fixed". */
static void print_role(const spt_model *m, int body)
{
    if (spt_joint_kind(m, body) == SPT_FIXED) {
        printf("fixed");
        return;
    }
    if (spt_joint_is_prescribed(m, body)) {
        printf("prescribed speed");
        return;
    }
    for (int i = 0; i < spt_nfree(m); i++)
        if (spt_free_body(m, i) == body)
            printf("free, q%d", i + 1);
}

/* Depth-first from the ground; parents precede children, so an explicit stack of body
 * indices (children pushed in reverse) prints each subtree in the order listed. */
static int print_tree(const spt_model *m)
{
    int nb = spt_nbody(m);
    int *stack = malloc((size_t)(nb + 1) * sizeof *stack);
    int *depth = malloc((size_t)(nb + 1) * sizeof *depth);
    if (!stack || !depth) {
        free(stack);
        free(depth);
        return cli_error(EXIT_NUMERIC, "out of memory");
    }
    depth[0] = 0;
    for (int b = 1; b <= nb; b++)
        depth[b] = depth[spt_body_parent(m, b)] + 1;
    int top = 0;
    stack[top++] = SPT_GROUND;
    printf("bodies (%d), from the ground:\n", nb);
    while (top > 0) {
        int b = stack[--top];
        printf("  %*s%s", 2 * depth[b], "", spt_body_name(m, b));
        if (b != SPT_GROUND) {
            printf("  <- joint %s (%s, ", spt_joint_name(m, b), kind_text(spt_joint_kind(m, b)));
            print_role(m, b);
            printf(")");
        }
        printf("\n");
        for (int c = nb; c >= 1; c--)
            if (spt_body_parent(m, c) == b)
                stack[top++] = c;
    }
    free(stack);
    free(depth);
    return EXIT_OK;
}

/* The non-zero coefficients between the model's tolerances. */
static int print_correlations(const spt_model *m)
{
    int nt = spt_ntolerance(m);
    spt_tolerance *t = malloc((size_t)(nt ? nt : 1) * sizeof *t);
    double *R = malloc((size_t)(nt ? nt * nt : 1) * sizeof *R);
    if (!t || !R) {
        free(t);
        free(R);
        return cli_error(EXIT_NUMERIC, "out of memory");
    }
    for (int i = 0; i < nt; i++)
        t[i] = *spt_tolerance_at(m, i);
    int pairs = 0;
    if (nt && spt_correlation_matrix(m, nt, t, R, NULL) == SPT_OK)
        for (int i = 0; i < nt; i++)
            for (int k = i + 1; k < nt; k++)
                if (R[i + (size_t)nt * k] != 0) {
                    printf("%s  %s %s rho = ", pairs++ ? "" : "correlations:\n",
                           spt_param_name(m, t[i].param), spt_param_name(m, t[k].param));
                    cli_show(stdout, R[i + (size_t)nt * k], "?");
                    printf("\n");
                }
    if (nt > 1 && pairs == 0)
        printf("correlations: none (independent tolerances)\n");
    free(t);
    free(R);
    return EXIT_OK;
}

/* The closed loops: each with its ends, then equations, rank and degrees of freedom. */
static void print_loops(const spt_model *m, const spt_data *d)
{
    int nl = spt_nloop(m);
    if (nl == 0)
        return;
    printf("loops (%d):\n", nl);
    for (int i = 0; i < nl; i++) {
        const spt_loop *l = spt_loop_at(m, i);
        int hinge = l->type == SPT_LOOP_HINGE;
        printf("  %s: %s, body %s to %s (%d equations)\n", l->name, hinge ? "hinge" : "ball",
               spt_body_name(m, l->body), spt_body_name(m, l->to), hinge ? 5 : 3);
    }
    int eq = spt_nconstraint(m), rank = spt_constraint_rank(d);
    printf("constraint equations: %d, rank %d at the initial configuration%s\n", eq, rank,
           rank < eq ? " (dependent equations: a planar loop written in 3-D, or a redundant one)"
                     : "");
    printf("degrees of freedom: %d (%d free joints - rank %d): %d mode%s\n", spt_ndof(d),
           spt_nfree(m), rank, spt_ndof(d), spt_ndof(d) == 1 ? "" : "s");
}

int cmd_check(int argc, char **argv)
{
    cli_opts o;
    int rc = cli_parse(argc, argv, 0, help, &o);
    if (rc)
        return rc == CLI_HELP_DONE ? EXIT_OK : rc;
    spt_model *m = cli_load(&o, &rc);
    spt_data *d = m ? spt_data_create(m) : NULL;
    if (m && !d)
        rc = cli_error(EXIT_NUMERIC, "out of memory");
    if (!d)
        goto done;

    /* A model with no steady state is refused here, before any sweep: the same test
     * spt_equilibrium makes, at 1 rad/s, the nominal parameters and the initial values */
    if (spt_set_omega(d, 1.0) == SPT_OK) {
        spt_reset_q(d);
        if (spt_steady_state(d) == SPT_ENOSTEADY) {
            rc = cli_error(EXIT_MODEL, "%s: at Omega = 1 rad/s: %s", o.model, spt_data_error(d));
            goto done;
        }
    }
    printf("model %s: valid\n", o.model);
    rc = print_tree(m);
    if (rc)
        goto done;
    printf("free joints (%d):", spt_nfree(m));
    for (int i = 0; i < spt_nfree(m); i++)
        printf(" %s", spt_joint_name(m, spt_free_body(m, i)));
    printf("\nprescribed joints (%d):", spt_nprescribed(m));
    for (int i = 0; i < spt_nprescribed(m); i++)
        printf(" %s", spt_joint_name(m, spt_prescribed_body(m, i)));
    printf("\nparameters (%d):\n", spt_nparam(m) - 1);
    for (int i = 1; i < spt_nparam(m); i++) {
        printf("  %s = ", spt_param_name(m, i));
        cli_show(stdout, spt_param_nominal(m, i), "?");
        printf("\n");
    }
    printf("tolerances (%d):\n", spt_ntolerance(m));
    for (int i = 0; i < spt_ntolerance(m); i++) {
        const spt_tolerance *t = spt_tolerance_at(m, i);
        printf("  %s  +-", spt_param_name(m, t->param));
        cli_show(stdout, t->relative ? 100 * t->tol : t->tol, "?");
        printf("%s, %s, sigma = ", t->relative ? " %" : "",
               t->dist == SPT_DIST_UNIFORM ? "uniform" : "normal");
        cli_show(stdout, spt_tolerance_sigma(d, t), "?");
        printf("\n");
    }
    rc = print_correlations(m);
    print_loops(m, d);
done:
    spt_data_free(d);
    spt_model_free(m);
    cli_opts_free(&o);
    return rc;
}
