/* spintol check MODEL: parse, validate, and show what the program understood. */
#include <stdio.h>
#include <stdlib.h>

#include "src/cli/cli.h"

static const char help[] =
    "usage: spintol check MODEL\n"
    "\n"
    "Parse and validate a model file; print the body tree with its joints, the free and\n"
    "prescribed joints, the parameters, the tolerances, their correlations and the\n"
    "memory a solve needs; with closed loops, the loops, their constraint equations, the\n"
    "equations' rank at the initial configuration (closed from the joints' initial\n"
    "values) and the degrees of freedom left.  A malformed model gets FILE:LINE:COL:\n"
    "message on stderr and exit status 2, as does a model too large for the dense solvers\n"
    "(more than 4 GiB of workspace: about 3750 free joints), a file beyond the limits of\n"
    "docs/model-format.md (16 MiB, 64 levels of nesting, ...) and a model with no\n"
    "steady state (F, M^, K^ or C^ depending on the angle of a prescribed joint, tested\n"
    "at Omega = 1 rad/s, the nominal parameters and the initial values).\n"
    "\n"
    "options:\n"
    "  -h, --help   this text\n"
    "\n"
    "exit status: 0 ok, 1 usage or output error, 2 model error, 4 out of memory\n";

static const char *kind_text(spt_joint_type t)
{
    return t == SPT_REVOLUTE ? "revolute" : t == SPT_PRISMATIC ? "prismatic" : "fixed";
}

/* The joint's role: "free q1", "prescribed", or "fixed"; coord[body]: its free index. */
static void print_role(const spt_model *m, int body, const int *coord)
{
    if (spt_joint_kind(m, body) == SPT_FIXED) {
        printf("fixed");
        return;
    }
    if (spt_joint_is_prescribed(m, body)) {
        printf("prescribed speed");
        return;
    }
    if (coord[body] >= 0)
        printf("free, q%d", coord[body] + 1);
}

/* Indentation stops growing here: a chain of n bodies would print n²/2 spaces. */
#define MAX_INDENT 32

/* Depth-first from the ground; parents precede children, so an explicit stack of body
 * indices (children pushed in reverse) prints each subtree in the order listed.  The
 * children of each body are listed once (a counting sort by parent): O(bodies). */
static int print_tree(const spt_model *m)
{
    int nb = spt_nbody(m);
    size_t count = (size_t)nb + 2;
    int *block = malloc(5 * count * sizeof *block);
    if (!block)
        return cli_error(EXIT_NOMEM, "out of memory");
    int *stack = block, *depth = stack + count, *first = depth + count;
    int *child = first + count, *coord = child + count;
    depth[0] = 0;
    for (int b = 0; b <= nb; b++)
        first[b + 1] = 0, coord[b] = -1;
    first[0] = 0;
    for (int b = 1; b <= nb; b++) {
        depth[b] = depth[spt_body_parent(m, b)] + 1;
        first[spt_body_parent(m, b) + 1]++;
    }
    for (int b = 0; b <= nb; b++)
        first[b + 1] += first[b];
    for (int b = 0; b <= nb; b++) /* stack: a cursor per parent, for now */
        stack[b] = first[b];
    for (int b = 1; b <= nb; b++)
        child[stack[spt_body_parent(m, b)]++] = b;
    for (int i = 0; i < spt_nfree(m); i++)
        coord[spt_free_body(m, i)] = i;
    int top = 0;
    stack[top++] = SPT_GROUND;
    printf("bodies (%d), from the ground:\n", nb);
    while (top > 0) {
        int b = stack[--top];
        int indent = depth[b] < MAX_INDENT ? depth[b] : MAX_INDENT;
        printf("  %*s%s", 2 * indent, "", spt_body_name(m, b));
        if (b != SPT_GROUND) {
            printf("  <- joint %s (%s, ", spt_joint_name(m, b), kind_text(spt_joint_kind(m, b)));
            print_role(m, b, coord);
            printf(")");
            if (depth[b] > MAX_INDENT)
                printf("  [level %d]", depth[b]);
        }
        printf("\n");
        for (int c = first[b + 1] - 1; c >= first[b]; c--)
            stack[top++] = child[c];
    }
    free(block);
    return EXIT_OK;
}

/* The model's correlations, one per pair, as given (each is between two tolerances). */
static void print_correlations(const spt_model *m)
{
    int nc = spt_ncorrelation(m);
    if (nc == 0) {
        if (spt_ntolerance(m) > 1)
            printf("correlations: none (independent tolerances)\n");
        return;
    }
    printf("correlations (%d):\n", nc);
    for (int i = 0; i < nc; i++) {
        int a, b;
        double rho;
        spt_correlation_at(m, i, &a, &b, &rho);
        printf("  %s %s rho = ", spt_param_name(m, a), spt_param_name(m, b));
        cli_show(stdout, rho, "?");
        printf("\n");
    }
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
    spt_data *d = NULL;
    if (m && !(rc = cli_workspace(m, o.model)) && !(d = spt_data_create(m)))
        rc = cli_error(EXIT_NOMEM, "out of memory");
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
    print_correlations(m);
    print_loops(m, d);
    printf("workspace per solve: ");
    cli_bytes(stdout, spt_workspace_bytes(m));
    printf(" (the limit: 4 GiB)\n");
done:
    spt_data_free(d);
    spt_model_free(m);
    cli_opts_free(&o);
    return rc;
}
