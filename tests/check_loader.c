/* Model files: the examples against models built through the C API, every kind of key,
 * and every malformed input of tests/data/invalid/<case>/ with its line and column. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "spintol.h"
#include "suites.h"
#include "tests/closed_form.h"
#include "tests/fixtures.h"
#include "tests/testutil.h"

#define INVALID_DIR "tests/data/invalid"

/* omega_j of two models at a speed (each solved from its initial guess), to rtol. */
static void same_frequencies(const spt_model *a, const spt_model *b, double omega, double rtol)
{
    ck_assert_int_eq(spt_nfree(a), spt_nfree(b));
    spt_data *da = fx_equilibrium_at(a, omega), *db = fx_equilibrium_at(b, omega);
    for (int j = 0; j < spt_nfree(a); j++) {
        double wa = spt_omega_n(da)[j], wb = spt_omega_n(db)[j];
        ck_assert_msg(tu_rel_err(wa, wb) <= rtol, "Omega = %g: omega_%d %.17g vs %.17g",
                      omega, j + 1, wa, wb);
    }
    spt_data_free(da);
    spt_data_free(db);
}

START_TEST(test_double_pendulum_example)
{
    spt_model *y = fx_load_file("examples/double_pendulum.yaml");
    spt_model *c = fx_paper_pendulum(2);
    ck_assert_int_eq(spt_nfree(y), 2);
    ck_assert_int_eq(spt_nprescribed(y), 1);
    ck_assert_str_eq(spt_joint_name(y, spt_free_body(y, 0)), "theta1");
    ck_assert_str_eq(spt_joint_name(y, spt_free_body(y, 1)), "theta2");
    ck_assert_str_eq(spt_joint_name(y, spt_prescribed_body(y, 0)), "spin");
    ck_assert_int_eq(spt_body_parent(y, 3), 2);
    const double speeds[] = {0, 0.5, 1.8948, 2.5, 3.1, 4.7, 6};
    for (size_t i = 0; i < sizeof speeds / sizeof *speeds; i++)
        same_frequencies(y, c, speeds[i], 1e-12);
    /* the tolerances as written: L1 3 % relative normal, L2 +-0.03 uniform */
    ck_assert_int_eq(spt_ntolerance(y), 2);
    const spt_tolerance *t1 = spt_tolerance_at(y, 0), *t2 = spt_tolerance_at(y, 1);
    ck_assert_int_eq(t1->param, spt_param_index(y, "L1"));
    ck_assert_double_rel(t1->tol, 0.03, 1e-15);
    ck_assert_int_eq(t1->relative, 1);
    ck_assert_int_eq(t1->dist, SPT_DIST_NORMAL);
    ck_assert_int_eq(t2->param, spt_param_index(y, "L2"));
    ck_assert_double_rel(t2->tol, 0.03, 1e-15);
    ck_assert_int_eq(t2->relative, 0);
    ck_assert_int_eq(t2->dist, SPT_DIST_UNIFORM);
    spt_model_free(y);
    spt_model_free(c);
}
END_TEST

/* The simple pendulum file against its closed form, below and above the critical speed. */
START_TEST(test_simple_pendulum_example)
{
    spt_model *m = fx_load_file("examples/simple_pendulum.yaml");
    ck_assert_int_eq(spt_nfree(m), 1);
    ck_assert_str_eq(spt_joint_name(m, spt_free_body(m, 0)), "theta");
    ck_assert_double_eq(spt_param_nominal(m, spt_param_index(m, "m")), 3);
    ck_assert_double_eq(spt_param_nominal(m, spt_param_index(m, "L")), 1);
    spt_data *d = spt_data_create(m);
    const double speeds[] = {1.5, 3, 4.5, 6};
    for (size_t i = 0; i < sizeof speeds / sizeof *speeds; i++) {
        double W = speeds[i];
        ck_assert_int_eq(spt_set_omega(d, W), SPT_OK);
        ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
        ck_assert_double_rel(spt_omega_n(d)[0], cf_pendulum_omega(1, W), 1e-10);
    }
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* A model file's parameters and bodies down to the bar's joint, without its mass: the
 * simple pendulum with L = 1.2. */
#define BAR_ON_THE_SHAFT                                                                   \
    "parameters: {m: 3, L: 1.2}\n"                                                         \
    "bodies:\n" FX_YAML_SHAFT                                                              \
    "  - name: bar\n"                                                                      \
    "    joint: {name: theta, parent: shaft, axis: [0, 1, 0]}\n"

/* The same bar written four ways: a rod; an inertia about its centre; two half rods in a
 * mass list; a point mass plus the rest as an inertia.  All give the same frequencies. */
static const char bar_rod[] =
    BAR_ON_THE_SHAFT
    "    rod: {mass: m, length: L, direction: [0, 0, -1]}\n";
static const char bar_inertia[] =
    BAR_ON_THE_SHAFT
    "    inertia: {mass: m, com: [0, 0, -L/2], I: [m*L^2/12, m*L^2/12, 0, 0, 0, 0]}\n";
static const char bar_halves[] =
    BAR_ON_THE_SHAFT
    "    mass:\n"
    "      - rod: {mass: m/2, length: L/2, direction: [0, 0, -2]}\n"
    "      - rod: {mass: m/2, length: L/2, direction: [0, 0, -1], at: [0, 0, -L/2]}\n";
/* Half the mass as a point at the centre, half as an inertia there carrying the whole
 * bar's m L^2/12 (the three-value, principal form of I). */
static const char bar_point[] =
    BAR_ON_THE_SHAFT
    "    point: {mass: m/2, at: [0, 0, -L/2]}\n"
    "    inertia: {mass: m/2, com: [0, 0, -L/2], I: [m*L^2/12, m*L^2/12, 0]}\n";

START_TEST(test_mass_elements)
{
    spt_model *rod = fx_load_text(bar_rod);
    const char *others[] = {bar_inertia, bar_halves, bar_point};
    for (size_t i = 0; i < sizeof others / sizeof *others; i++) {
        spt_model *m = fx_load_text(others[i]);
        same_frequencies(rod, m, 2, 1e-12);
        same_frequencies(rod, m, 5, 1e-12);
        spt_model_free(m);
    }
    spt_model_free(rod);
}
END_TEST

/* A joint frame turned by `rotation`: axis z of a frame turned -90 deg about x is the
 * parent's y, and the rod direction [0, 1, 0] in that frame is the parent's -z, so this
 * is the plain pendulum.  Also: defaults (joint name = body name, type revolute,
 * gravity), block style, a prismatic joint that is only fixed. */
static const char rotated[] =
    "name: rotated\n"
    "parameters:\n"
    "  m: 3\n"
    "  L: 1.2\n"
    "bodies:\n"
    "  - name: shaft\n"
    "    joint:\n"
    "      name: spin\n"
    "      parent: ground\n"
    "      speed: Omega\n"
    "  - name: bar\n"
    "    joint:\n"
    "      parent: shaft\n"
    "      rotation: {axis: [1, 0, 0], angle: -pi/2}\n"
    "    rod: {mass: m, length: L, direction: [0, 1, 0]}\n";

START_TEST(test_rotation_and_defaults)
{
    spt_model *a = fx_load_text(bar_rod), *b = fx_load_text(rotated);
    ck_assert_str_eq(spt_joint_name(b, spt_free_body(b, 0)), "bar");
    ck_assert_int_eq(spt_joint_kind(b, spt_free_body(b, 0)), SPT_REVOLUTE);
    same_frequencies(a, b, 1.5, 1e-12);
    same_frequencies(a, b, 5, 1e-12);
    spt_model_free(a);
    spt_model_free(b);
}
END_TEST

/* gravity, springs, a fixed joint, initial guess, every scalar key of a joint. */
static const char spring[] =
    "gravity: [0, 0, -g]\n"
    "parameters: {g: 9.80665, k: 40, m: 2}\n"
    "bodies:\n"
    "  - name: base\n"
    "    joint: {type: fixed, parent: ground, at: [0, 0, 1]}\n"
    "  - name: slider\n"
    "    joint: {type: prismatic, parent: base, axis: [0, 0, 1], stiffness: k, rest: 0.1,\n"
    "            damping: 0.5, force: 0, initial: -0.2}\n"
    "    point: {mass: m}\n";

START_TEST(test_prismatic_spring)
{
    spt_model *m = fx_load_text(spring);
    ck_assert_int_eq(spt_nfree(m), 1);
    ck_assert_int_eq(spt_joint_kind(m, 1), SPT_FIXED);
    ck_assert_int_eq(spt_joint_kind(m, 2), SPT_PRISMATIC);
    spt_data *d = spt_data_create(m);
    ck_assert_int_eq(spt_equilibrium(d, NULL), SPT_OK);
    /* k (q - rest) = -m g: q* = 0.1 - m g / k; omega^2 = k/m */
    ck_assert_double_rel(spt_q(d)[0], 0.1 - 2 * 9.80665 / 40, 1e-12);
    ck_assert_double_rel(spt_omega_n(d)[0], sqrt(20.0), 1e-12);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

START_TEST(test_tolerance_forms)
{
    spt_model *m = fx_load_text("parameters: {a: 2, b: 3, c: 4, d: 5}\n"
                             "bodies:\n"
                             "  - name: bar\n"
                             "    joint: {parent: ground, axis: [0, 1, 0]}\n"
                             "    rod: {mass: a, length: b, direction: [0, 0, -1]}\n"
                             "tolerances:\n"
                             "  a: 0.5 %\n"
                             "  b: {tol: 2%, dist: uniform}\n"
                             "  c: 1/8\n"
                             "  d: {tol: 0.25}\n");
    ck_assert_int_eq(spt_ntolerance(m), 4);
    const struct {
        double tol;
        int relative;
        spt_dist dist;
    } want[] = {{0.005, 1, SPT_DIST_NORMAL},
                {0.02, 1, SPT_DIST_UNIFORM},
                {0.125, 0, SPT_DIST_NORMAL},
                {0.25, 0, SPT_DIST_NORMAL}};
    for (int i = 0; i < 4; i++) {
        const spt_tolerance *t = spt_tolerance_at(m, i);
        ck_assert_int_eq(t->param, i + 1);
        ck_assert_double_rel(t->tol, want[i].tol, 1e-15);
        ck_assert_int_eq(t->relative, want[i].relative);
        ck_assert_int_eq(t->dist, want[i].dist);
    }
    spt_model_free(m);
}
END_TEST

START_TEST(test_correlation)
{
    spt_model *m = fx_load_text("parameters: {a: 2, b: 3, c: 4}\n"
                             "bodies:\n"
                             "  - name: bar\n"
                             "    joint: {parent: ground, axis: [0, 1, 0]}\n"
                             "    rod: {mass: a, length: b, direction: [0, 0, -1]}\n"
                             "tolerances: {a: 1%, b: 2%, c: 0.1}\n"
                             "correlation:\n"
                             "  - [a, c, 0.25]\n"
                             "  - [c, b, -0.5]\n");
    spt_tolerance t[3];
    for (int i = 0; i < 3; i++)
        t[i] = *spt_tolerance_at(m, i);
    double R[9];
    ck_assert_int_eq(spt_correlation_matrix(m, 3, t, R, NULL), SPT_OK);
    const double want[9] = {1, 0, 0.25, 0, 1, -0.5, 0.25, -0.5, 1};
    for (int k = 0; k < 9; k++)
        ck_assert_double_eq(R[k], want[k]);
    spt_model_free(m);
}
END_TEST

/* Every folder of tests/data/invalid: model.yaml fails with the error record's source =
 * its path, line and column = the first line of `expected` (LINE:COL), a text that
 * contains its second line, and the status named by its third. */
START_TEST(test_invalid_models)
{
    static const char *const names[] = {"SPT_OK",      "SPT_EINVAL",    "SPT_ENOMEM",
                                        "SPT_ENAME",   "SPT_EMODEL",    "SPT_EDOMAIN"};
    DIR *dir = opendir(INVALID_DIR);
    ck_assert_msg(dir != NULL, "no %s (run the tests from the project root)", INVALID_DIR);
    int cases = 0, failures = 0;
    struct dirent *e;
    while ((e = readdir(dir))) {
        if (e->d_name[0] == '.')
            continue;
        char path[512], exp_path[512];
        snprintf(path, sizeof path, "%s/%s/model.yaml", INVALID_DIR, e->d_name);
        snprintf(exp_path, sizeof exp_path, "%s/%s/expected", INVALID_DIR, e->d_name);
        char *expected = fx_read_file(exp_path);
        ck_assert_msg(expected != NULL, "%s: no expected file", e->d_name);
        char *loc = strtok(expected, "\n"), *sub = strtok(NULL, "\n"), *st = strtok(NULL, "\n");
        ck_assert_msg(loc && sub, "%s: expected needs LINE:COL and a message", e->d_name);
        int line = 0, col = 0;
        ck_assert_msg(sscanf(loc, "%d:%d", &line, &col) == 2, "%s: '%s' is not LINE:COL",
                      e->d_name, loc);
        spt_error err;
        spt_model *m = spt_load_model(path, &err);
        int ok = m == NULL && err.line == line && err.column == col &&
                 strcmp(err.source, path) == 0 && strstr(err.text, sub);
        if (ok && st)
            ok = err.status > 0 && err.status < (int)(sizeof names / sizeof *names) &&
                 strcmp(names[err.status], st) == 0;
        if (!ok) {
            fprintf(stderr, "invalid/%s: got %s:%d:%d: '%s' (status %d), expected %d:%d: '%s' (%s)\n",
                    e->d_name, err.source, err.line, err.column, m ? "a model" : err.text,
                    err.status, line, col, sub, st ? st : "");
            failures++;
        }
        spt_model_free(m);
        free(expected);
        cases++;
    }
    closedir(dir);
    ck_assert_int_ge(cases, 40);
    ck_assert_msg(failures == 0, "%d of %d invalid models not reported as expected", failures,
                  cases);
}
END_TEST

START_TEST(test_load_errors)
{
    /* a file that cannot be read: no line or column */
    spt_error err;
    ck_assert_ptr_null(spt_load_model("no/such/file.yaml", &err));
    ck_assert_int_eq(err.status, SPT_EINVAL);
    ck_assert_str_eq(err.source, "no/such/file.yaml");
    ck_assert_int_eq(err.line, 0);
    ck_assert_int_eq(err.column, 0);
    ck_assert_ptr_nonnull(strstr(err.text, "cannot open"));
    ck_assert_ptr_null(spt_load_model(NULL, &err));
    ck_assert_int_eq(err.status, SPT_EINVAL);
    ck_assert_str_eq(err.source, "");
    ck_assert_ptr_null(spt_load_model_text(NULL, 3, "none.yaml", &err));
    ck_assert_int_eq(err.status, SPT_EINVAL);
    ck_assert_str_eq(err.source, "none.yaml");
    /* a NULL record is allowed; a NULL name is "<model>"; a long one is cut, terminated */
    ck_assert_ptr_null(spt_load_model_text("bodies: [", 9, NULL, NULL));
    ck_assert_ptr_null(spt_load_model_text("bodies: [", 9, NULL, &err));
    ck_assert_str_eq(err.source, "<model>");
    ck_assert_int_eq(err.status, SPT_EMODEL);
    ck_assert_int_gt(err.line, 0);
    char name[600];
    memset(name, 'x', sizeof name - 1);
    name[sizeof name - 1] = '\0';
    ck_assert_ptr_null(spt_load_model_text("bodies: [", 9, name, &err));
    ck_assert_uint_eq(strlen(err.source), sizeof err.source - 1);
    /* the length counts, not a terminator: the text stops before the second body */
    const char *text = bar_rod;
    ck_assert_ptr_null(spt_load_model_text(text, 60, "cut.yaml", &err));
    ck_assert_int_ne(err.status, SPT_OK);
    /* success clears the record */
    spt_model *m = spt_load_model_text(text, strlen(text), "whole.yaml", &err);
    ck_assert_ptr_nonnull(m);
    ck_assert_int_eq(err.status, SPT_OK);
    ck_assert_int_eq(err.line, 0);
    ck_assert_str_eq(err.text, "");
    ck_assert_str_eq(err.source, "whole.yaml");
    spt_model_free(m);
    /* a NUL byte inside the text */
    ck_assert_ptr_null(spt_load_model_text("name: \"a\\0b\"\nbodies: []\n", 24, "nul.yaml",
                                           &err));
    ck_assert_int_eq(err.status, SPT_EMODEL);
    /* bytes that are not text: the reader knows no line, the start stands for it */
    ck_assert_ptr_null(spt_load_model_text("\xff\xfe\x00", 3, "bin.yaml", &err));
    ck_assert_str_eq(err.source, "bin.yaml");
    ck_assert_int_eq(err.status, SPT_EMODEL);
    ck_assert_int_eq(err.line, 1);
    ck_assert_int_eq(err.column, 1);
    ck_assert_ptr_nonnull(strstr(err.text, "malformed YAML"));
}
END_TEST

/* No file name, no text: SPT_EINVAL and a record that says so. */
START_TEST(test_load_nothing)
{
    spt_error err = {.status = 0};
    ck_assert_ptr_null(spt_load_model(NULL, &err));
    ck_assert_int_eq(err.status, SPT_EINVAL);
    ck_assert_str_eq(err.text, "no model file given");
    err.status = 0;
    ck_assert_ptr_null(spt_load_model_text(NULL, 5, "x.yaml", &err));
    ck_assert_int_eq(err.status, SPT_EINVAL);
    ck_assert_str_eq(err.source, "x.yaml");
    ck_assert_str_eq(err.text, "no text");
    ck_assert_ptr_null(spt_load_model_text(NULL, 5, NULL, &err));
    ck_assert_str_eq(err.source, "<model>");
    /* no record at all */
    ck_assert_ptr_null(spt_load_model("no/such/file.yaml", NULL));
    ck_assert_ptr_null(spt_load_model(NULL, NULL));
    /* a file that is not a model: the status says what kind of error */
    err.status = 0;
    ck_assert_ptr_null(spt_load_model_text("bodies: []\n", 11, "none.yaml", &err));
    ck_assert_int_eq(err.status, SPT_EMODEL);
    ck_assert_str_eq(err.source, "none.yaml");
    ck_assert_int_gt(err.line, 0);
}
END_TEST

Suite *loader_suite(void)
{
    Suite *s = suite_create("loader");
    TCase *tc = tcase_create("files");
    tcase_add_test(tc, test_double_pendulum_example);
    tcase_add_test(tc, test_simple_pendulum_example);
    tcase_add_test(tc, test_mass_elements);
    tcase_add_test(tc, test_rotation_and_defaults);
    tcase_add_test(tc, test_prismatic_spring);
    tcase_add_test(tc, test_tolerance_forms);
    tcase_add_test(tc, test_correlation);
    suite_add_tcase(s, tc);
    tc = tcase_create("loader_errors");
    tcase_add_test(tc, test_load_errors);
    tcase_add_test(tc, test_load_nothing);
    suite_add_tcase(s, tc);
    TCase *bad = tcase_create("invalid");
    tcase_add_test(bad, test_invalid_models);
    suite_add_tcase(s, bad);
    return s;
}
