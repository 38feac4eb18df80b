/* The fixture catalogue (see tests/fixtures.h): models built through the public API. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tests/fixtures.h"

/* A construction step that must hold; the message says which and why not. */
#define REQUIRE(cond, ...)                                                                 \
    do {                                                                                   \
        if (!(cond))                                                                       \
            fx_fail(__FILE__, __LINE__, __VA_ARGS__);                                      \
    } while (0)

/* A building call that must return SPT_OK. */
#define REQUIRE_OK(m, call)                                                                \
    do {                                                                                   \
        int s_ = (call);                                                                   \
        REQUIRE(s_ == SPT_OK, "%s: %s (%s)", #call, spt_strerror(s_), spt_model_error(m)); \
    } while (0)

/* A handle-returning call (expression, parameter, body) that must not fail. */
static int handle(const spt_model *m, int h, const char *what)
{
    REQUIRE(h >= 0, "%s: %s (%s)", what, spt_strerror(-h), spt_model_error(m));
    return h;
}

static spt_model *model_new(void)
{
    spt_model *m = spt_model_create();
    REQUIRE(m != NULL, "spt_model_create: out of memory");
    return m;
}

/* ------------------------------------------------------------ building blocks ---- */

void fx_spin_joint(spt_model *m, spt_joint *j)
{
    spt_joint_init(j);
    j->name = "spin";
    j->prescribed = 1;
    j->speed = handle(m, spt_omega(m), "Omega");
}

int fx_shaft(spt_model *m)
{
    spt_joint j;
    fx_spin_joint(m, &j);
    j.line = 1, j.col = 1;
    int shaft = handle(m, spt_body_add(m, "shaft", &j), "the shaft");
    REQUIRE(shaft == 1, "the shaft is body %d, not 1", shaft);
    return shaft;
}

void fx_hinge(spt_joint *j, const char *name, int parent)
{
    spt_joint_init(j);
    j->name = name;
    j->parent = parent;
    j->axis[1] = SPT_ONE, j->axis[2] = SPT_ZERO;
}

void fx_hanging_rod(spt_model *m, int body, spt_expr mass, spt_expr length)
{
    spt_expr down[3] = {SPT_ZERO, SPT_ZERO, handle(m, spt_const(m, -1), "-1")};
    spt_expr origin[3] = {SPT_ZERO, SPT_ZERO, SPT_ZERO};
    REQUIRE_OK(m, spt_add_rod(m, body, mass, length, down, origin));
}

spt_expr fx_expr(spt_model *m, const char *text)
{
    int col = 0;
    spt_expr e = spt_parse(m, text, &col);
    REQUIRE(e >= 0, "spt_parse(\"%s\"): %s (column %d)", text, spt_model_error(m), col);
    return e;
}

void fx_finalize(spt_model *m)
{
    REQUIRE_OK(m, spt_model_finalize(m));
}

/* ---------------------------------------------------------------------- models ---- */

/* nbars uniform bars of `mass` and `length`, hinged about y end to end on the shaft;
 * one bar has the simple pendulum's names (L, bar, theta), more are numbered. */
static spt_model *bars(int nbars, double mass, double length)
{
    spt_model *m = model_new();
    spt_expr em = handle(m, spt_param(m, "m", mass), "parameter m");
    int parent = fx_shaft(m);
    spt_expr prev_length = SPT_ZERO;
    for (int i = 0; i < nbars; i++) {
        char pname[24], bname[24], jname[24];
        if (nbars == 1) {
            snprintf(pname, sizeof pname, "L");
            snprintf(bname, sizeof bname, "bar");
            snprintf(jname, sizeof jname, "theta");
        } else {
            snprintf(pname, sizeof pname, "L%d", i + 1);
            snprintf(bname, sizeof bname, "bar%d", i + 1);
            snprintf(jname, sizeof jname, "theta%d", i + 1);
        }
        spt_expr L = handle(m, spt_param(m, pname, length), pname);
        spt_joint j;
        fx_hinge(&j, jname, parent);
        if (i > 0)
            j.at[2] = handle(m, spt_unary(m, SPT_OP_NEG, prev_length), "-L");
        parent = handle(m, spt_body_add(m, bname, &j), bname);
        fx_hanging_rod(m, parent, em, L);
        prev_length = L;
    }
    fx_finalize(m);
    return m;
}

spt_model *fx_pendulum(double mass, double L)
{
    return bars(1, mass, L);
}

spt_model *fx_paper_pendulum(int nbars)
{
    REQUIRE(nbars >= 1, "a pendulum of %d bars", nbars);
    return bars(nbars, 3.0, 1.0);
}

const double fx_model3d_q[FX_MODEL3D_NFREE] = {0.387, -0.291, 0.0731};

/* Three expressions from text. */
static void vec3(spt_model *m, spt_expr v[3], const char *x, const char *y, const char *z)
{
    v[0] = fx_expr(m, x);
    v[1] = fx_expr(m, y);
    v[2] = fx_expr(m, z);
}

/* A rigid body with the inertia tensor [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about its centre of
 * mass.  The tensors below are physical: their principal moments (shaft 0.02121,
 * 0.02876, 0.03213; A 0.002203, 0.003538, 0.004359; B 0.00169, 0.002608, 0.003302;
 * C 0.00078, 0.001064, 0.001357) are positive and obey the triangle inequality. */
static void inertia(spt_model *m, int body, const char *mass, const char *com[3],
                    const double I[6])
{
    spt_expr c[3], J[6];
    vec3(m, c, com[0], com[1], com[2]);
    for (int k = 0; k < 6; k++)
        J[k] = handle(m, spt_const(m, I[k]), "an inertia");
    REQUIRE_OK(m, spt_add_inertia(m, body, fx_expr(m, mass), c, J));
}

/* The 3-D model's three arms: each a joint (its frame, spring, damper and start) and the
 * body it moves, declared at line:col of an imagined model file. */
typedef struct {
    const char *body, *joint;
    int line, col;
    spt_joint_type type;
    const char *at[3], *rotation_axis[3], *rotation_angle, *axis[3];
    const char *stiffness, *rest, *damping, *initial; /* NULL: none */
} arm;

static const arm arms[3] = {
    /* A: tilted revolute, placed off the axis in every direction, turned joint frame */
    {"arm_a", "hinge_a", 7, 9, SPT_REVOLUTE, {"0.213", "-0.087", "0.131"},
     {"0.4", "-0.2", "1"}, "0.37", {"0.3", "1", "0.2"}, "7.913", "0.117", "c", "0.05"},
    /* B: revolute about a second, non-parallel axis, hinged near A's tip */
    {"arm_b", "hinge_b", 12, 9, SPT_REVOLUTE, {"0.1 + a/2", "0.02 - 0.1*L1", "-0.03 - 0.97*L1"},
     {"1", "0.3", "-0.2"}, "-0.52", {"1", "-0.4", "0.5"}, "k2", "-0.083", NULL, NULL},
    /* C: a slider with a linear spring */
    {"slider", "slider_c", 18, 9, SPT_PRISMATIC, {"0.071", "-0.052", "-0.318"},
     {"0.2", "1", "0.1"}, "0.61", {"0.2", "0.5", "-1"}, "kp", "0.043", "0.5*c", NULL},
};

/* Add arm a on `parent`; it must become body `want`. */
static int add_arm(spt_model *m, const arm *a, int parent, int want)
{
    spt_joint j;
    spt_joint_init(&j);
    j.name = a->joint;
    j.type = a->type;
    j.line = a->line, j.col = a->col;
    j.parent = parent;
    vec3(m, j.at, a->at[0], a->at[1], a->at[2]);
    vec3(m, j.rotation_axis, a->rotation_axis[0], a->rotation_axis[1], a->rotation_axis[2]);
    j.rotation_angle = fx_expr(m, a->rotation_angle);
    vec3(m, j.axis, a->axis[0], a->axis[1], a->axis[2]);
    j.stiffness = fx_expr(m, a->stiffness);
    j.rest = fx_expr(m, a->rest);
    if (a->damping)
        j.damping = fx_expr(m, a->damping);
    if (a->initial)
        j.initial = fx_expr(m, a->initial);
    int b = handle(m, spt_body_add(m, a->body, &j), a->body);
    REQUIRE(b == want, "%s is body %d, not %d", a->body, b, want);
    return b;
}

/* A point mass of `mass` at `at` on a body. */
static void point(spt_model *m, int body, const char *mass, const char *x, const char *y,
                  const char *z)
{
    spt_expr at[3];
    vec3(m, at, x, y, z);
    REQUIRE_OK(m, spt_add_point(m, body, fx_expr(m, mass), at));
}

/* A rod of `mass` and `length` along `dir` from `at` on a body. */
static void rod(spt_model *m, int body, const char *mass, const char *length,
                const char *dir[3], const char *at[3])
{
    spt_expr d[3], a[3];
    vec3(m, d, dir[0], dir[1], dir[2]);
    vec3(m, a, at[0], at[1], at[2]);
    REQUIRE_OK(m, spt_add_rod(m, body, fx_expr(m, mass), fx_expr(m, length), d, a));
}

spt_model *fx_model3d(const fx_model3d_options *o)
{
    spt_model *m = model_new();
    handle(m, spt_param(m, "L1", 0.731), "L1");
    handle(m, spt_param(m, "mB", 1.237), "mB");
    handle(m, spt_param(m, "k2", 11.37), "k2");
    handle(m, spt_param(m, "a", 0.0837), "a");
    handle(m, spt_param(m, "kp", 83.1), "kp");
    handle(m, spt_param(m, "c", o ? o->damping : 0), "c");
    int shaft_free = o && o->shaft_free;

    /* the shaft: spins about z; its own inertia matters only when it is free */
    spt_joint j;
    fx_spin_joint(m, &j);
    j.line = 3, j.col = 5;
    if (shaft_free) {
        j.prescribed = 0;
        j.speed = SPT_ZERO;
    }
    int shaft = handle(m, spt_body_add(m, "shaft", &j), "shaft");
    REQUIRE(shaft == 1, "the shaft is body %d, not 1", shaft);
    const char *c0[3] = {"0.011", "-0.007", "0.153"};
    inertia(m, shaft, "2.113", c0,
            (const double[6]){0.0317, 0.0291, 0.0213, 0.0011, -0.0007, 0.0005});

    int A = add_arm(m, &arms[0], shaft, 2);
    rod(m, A, "0.853", "L1", (const char *[3]){"0.1", "-0.2", "-1"},
        (const char *[3]){"0.05", "0.02", "-0.03"});
    const char *ca[3] = {"0.031", "-0.024", "-0.21"};
    inertia(m, A, "0.317", ca,
            (const double[6]){0.0041, 0.0037, 0.0023, 0.0004, -0.0003, 0.0002});

    int B = add_arm(m, &arms[1], A, 3);
    point(m, B, "mB", "0.043", "0.119", "-0.287");
    rod(m, B, "0.291", "0.412", (const char *[3]){"-0.3", "0.8", "-0.5"},
        (const char *[3]){"0", "0", "0"});
    const char *cb[3] = {"-0.017", "0.052", "-0.143"};
    inertia(m, B, "0.2", cb,
            (const double[6]){0.0026, 0.0031, 0.0019, -0.0003, 0.0002, 0.0004});

    int C = add_arm(m, &arms[2], B, 4);
    point(m, C, "0.419", "0.012", "-0.031", "-0.02");
    const char *cc[3] = {"0.01", "0.02", "-0.015"};
    inertia(m, C, "0.15", cc,
            (const double[6]){0.0012, 0.0009, 0.0011, 0.0001, -0.0002, 0.0001});

    fx_finalize(m);
    REQUIRE(spt_nfree(m) == (shaft_free ? 4 : 3), "model3d: %d free coordinates", spt_nfree(m));
    return m;
}

spt_model *fx_chain(int n)
{
    REQUIRE(n >= 1, "a chain of %d links", n);
    spt_model *m = model_new();
    spt_expr mass = handle(m, spt_param(m, "m", 0.731), "m");
    spt_expr L = handle(m, spt_param(m, "L", 0.5), "L");
    spt_expr k = handle(m, spt_param(m, "k", 25.0), "k");
    spt_expr minus_L = handle(m, spt_unary(m, SPT_OP_NEG, L), "-L");
    int parent = fx_shaft(m);
    for (int i = 0; i < n; i++) {
        char name[32], jname[32];
        snprintf(name, sizeof name, "link%d", i + 1);
        snprintf(jname, sizeof jname, "q%d", i + 1);
        spt_joint j;
        spt_joint_init(&j);
        j.name = jname;
        j.parent = parent;
        j.at[2] = i ? minus_L : SPT_ZERO;
        j.axis[2] = SPT_ZERO;
        j.axis[i % 2 ? 0 : 1] = SPT_ONE;
        j.stiffness = k;
        parent = handle(m, spt_body_add(m, name, &j), name);
        fx_hanging_rod(m, parent, mass, L);
    }
    fx_finalize(m);
    return m;
}

/* The Porter governor (examples/porter_governor.yaml) through the C API: spindle "spin",
 * arms "a1", "a2" (balls m at -l), sleeve "s" (M), massless links "b1", "b2" on the
 * sleeve, loops "ball1", "ball2" (the links' ends at the balls). */
spt_model *fx_porter(double m_ball, double M_sleeve, double l_arm)
{
    spt_model *m = model_new();
    spt_expr mass = handle(m, spt_param(m, "m", m_ball), "m");
    spt_expr M = handle(m, spt_param(m, "M", M_sleeve), "M");
    spt_expr l = handle(m, spt_param(m, "l", l_arm), "l");
    spt_expr minus_l = handle(m, spt_unary(m, SPT_OP_NEG, l), "-l");
    spt_expr minus_one = handle(m, spt_const(m, -1), "-1");
    spt_expr start = handle(m, spt_const(m, 0.9), "0.9");
    int spindle = fx_shaft(m);
    spt_joint j;
    int arm[2], link[2];
    const char *arm_names[2] = {"arm1", "arm2"}, *arm_joints[2] = {"a1", "a2"};
    const char *link_names[2] = {"link1", "link2"}, *link_joints[2] = {"b1", "b2"};
    for (int side = 0; side < 2; side++) {
        fx_hinge(&j, arm_joints[side], spindle);
        j.axis[1] = side ? SPT_ONE : minus_one;
        j.initial = start;
        arm[side] = handle(m, spt_body_add(m, arm_names[side], &j), arm_names[side]);
        spt_expr at[3] = {SPT_ZERO, SPT_ZERO, minus_l};
        REQUIRE_OK(m, spt_add_point(m, arm[side], mass, at));
    }
    spt_joint_init(&j);
    j.name = "s";
    j.type = SPT_PRISMATIC;
    j.parent = spindle;
    spt_joint_set_axis(&j, SPT_ZERO, SPT_ZERO, minus_one);
    j.initial = handle(m, spt_const(m, 0.37), "0.37");
    int sleeve = handle(m, spt_body_add(m, "sleeve", &j), "sleeve");
    spt_expr origin[3] = {SPT_ZERO, SPT_ZERO, SPT_ZERO};
    REQUIRE_OK(m, spt_add_point(m, sleeve, M, origin));
    for (int side = 0; side < 2; side++) {
        fx_hinge(&j, link_joints[side], sleeve);
        j.axis[1] = side ? minus_one : SPT_ONE;
        j.initial = start;
        link[side] = handle(m, spt_body_add(m, link_names[side], &j), link_names[side]);
    }
    for (int side = 0; side < 2; side++) {
        spt_loop lp;
        spt_loop_init(&lp);
        lp.name = side ? "ball2" : "ball1";
        lp.body = link[side];
        lp.at[2] = l;
        lp.to = arm[side];
        lp.to_at[2] = minus_l;
        handle(m, spt_add_loop(m, &lp), lp.name);
    }
    fx_finalize(m);
    return m;
}

/* ------------------------------------------------------------------ workspaces ---- */

spt_data *fx_data_at(const spt_model *m, double omega)
{
    spt_data *d = spt_data_create(m);
    REQUIRE(d != NULL, "spt_data_create: NULL (model not finalized, or out of memory)");
    int status = spt_set_omega(d, omega);
    REQUIRE(status == SPT_OK, "spt_set_omega(%g): %s", omega, spt_data_error(d));
    return d;
}

spt_data *fx_equilibrium_at(const spt_model *m, double omega)
{
    spt_data *d = fx_data_at(m, omega);
    int status = spt_equilibrium(d, NULL);
    REQUIRE(status == SPT_OK, "equilibrium at Omega = %g: %s", omega, spt_data_error(d));
    REQUIRE(spt_n_unstable(d) == 0, "equilibrium at Omega = %g: %d unstable modes", omega,
            spt_n_unstable(d));
    return d;
}

void fx_linearize_at(spt_data *d, const double *q)
{
    size_t n = (size_t)spt_nfree(spt_data_model(d));
    memcpy(spt_q(d), q, n * sizeof *q);
    int status = spt_linearize(d);
    REQUIRE(status == SPT_OK, "spt_linearize: %s", spt_data_error(d));
}

void fx_stiffness_at(spt_data *d, const double *q, double *K)
{
    size_t n = (size_t)spt_nfree(spt_data_model(d));
    fx_linearize_at(d, q);
    memcpy(K, spt_stiffness_matrix(d), n * n * sizeof *K);
}

void fx_mass_at(spt_data *d, const double *q, double *M)
{
    size_t n = (size_t)spt_nfree(spt_data_model(d));
    fx_linearize_at(d, q);
    memcpy(M, spt_mass_matrix(d), n * n * sizeof *M);
}

spt_tolerance fx_tolerance(const spt_model *m, const char *param, double T)
{
    int p = spt_param_index(m, param);
    REQUIRE(p > 0, "no parameter '%s' to put a tolerance on", param);
    return (spt_tolerance){.param = p, .tol = T, .relative = 1, .dist = SPT_DIST_NORMAL};
}

void fx_bad_tolerances(const spt_model *m, const char *param,
                       fx_bad_tolerance bad[FX_NBAD_TOLERANCES])
{
    spt_tolerance good = fx_tolerance(m, param, 0.03);
    for (int k = 0; k < FX_NBAD_TOLERANCES; k++) {
        bad[k].t = good;
        snprintf(bad[k].named, sizeof bad[k].named, "'%s'", param);
    }
    bad[0].t.param = 100;
    snprintf(bad[0].named, sizeof bad[0].named, "100");
    bad[1].t.param = -1;
    snprintf(bad[1].named, sizeof bad[1].named, "-1");
    bad[2].t.tol = -0.1;
    bad[3].t.tol = NAN;
    bad[4].t.dist = (spt_dist)7;
}

/* ----------------------------------------------------------------------- files ---- */

spt_model *fx_load_text(const char *text)
{
    spt_error err = {.status = -1};
    spt_model *m = spt_load_model_text(text, strlen(text), "test.yaml", &err);
    REQUIRE(m != NULL && err.status == SPT_OK, "loading %s:%d:%d: %s (status %d)", err.source,
            err.line, err.column, err.text, err.status);
    REQUIRE(strcmp(err.source, "test.yaml") == 0, "error record source '%s'", err.source);
    return m;
}

spt_model *fx_load_file(const char *path)
{
    spt_error err = {.status = -1};
    spt_model *m = spt_load_model(path, &err);
    REQUIRE(m != NULL && err.status == SPT_OK, "loading %s:%d:%d: %s (status %d)", err.source,
            err.line, err.column, err.text, err.status);
    return m;
}

char *fx_read_file(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    size_t cap = 1 << 16, len = 0, got;
    char *buf = malloc(cap + 1);
    while (buf && (got = fread(buf + len, 1, cap - len, f)) > 0) {
        len += got;
        if (len == cap) {
            char *grown = realloc(buf, 2 * cap + 1);
            if (!grown) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = grown;
            cap *= 2;
        }
    }
    fclose(f);
    if (buf)
        buf[len] = '\0';
    return buf;
}

void fx_write_file(const char *dir, const char *name, const char *text, char *path, size_t len)
{
    snprintf(path, len, "%s/%s", dir, name);
    FILE *f = fopen(path, "w");
    REQUIRE(f != NULL, "cannot write %s", path);
    fputs(text, f);
    REQUIRE(fclose(f) == 0, "cannot write %s", path);
}

/* ------------------------------------------------------------- the command ---- */

const char *fx_spintol(void)
{
    const char *p = getenv("SPINTOL");
    return p && *p ? p : "build/spintol";
}

void fx_scratch(char dir[64])
{
    snprintf(dir, 64, "/tmp/spintol-test-XXXXXX");
    REQUIRE(mkdtemp(dir) != NULL, "cannot create a scratch directory");
}

void fx_scratch_remove(const char *dir)
{
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", dir);
}

int fx_run(const char *dir, const char *args, char **out, char **err)
{
    char cmd[4096], o[128], e[128];
    snprintf(o, sizeof o, "%s/stdout", dir);
    snprintf(e, sizeof e, "%s/stderr", dir);
    snprintf(cmd, sizeof cmd, "%s %s >'%s' 2>'%s' </dev/null", fx_spintol(), args, o, e);
    int st = system(cmd);
    REQUIRE(st != -1, "cannot run %s", cmd);
    if (out)
        *out = fx_read_file(o);
    if (err)
        *err = fx_read_file(e);
    unlink(o);
    unlink(e);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}
