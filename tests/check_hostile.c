/* Hostile or careless input: files beyond the loader's limits (size, nesting, anchors,
 * aliases), models whose loading used to be quadratic, models too large for the dense
 * workspace, and the command's words and exit statuses when something goes wrong (write
 * errors, out-of-range options, overflow, out of memory, a search that stops early).
 * Big inputs are generated here, at test time; none is committed. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <lapacke.h>

#include "spintol.h"
#include "suites.h"
#include "testutil.h"

/* ------------------------------------------------------------- helpers ---- */

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* A growing text. */
typedef struct {
    char *s;
    size_t len, cap;
} text;

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
static void put(text *t, const char *fmt, ...)
{
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int w = vsnprintf(t->s ? t->s + t->len : NULL, t->s ? t->cap - t->len : 0, fmt, ap);
        va_end(ap);
        ck_assert_int_ge(w, 0);
        if (t->s && t->len + (size_t)w < t->cap) {
            t->len += (size_t)w;
            return;
        }
        size_t cap = t->cap ? 2 * t->cap : 4096;
        while (cap < t->len + (size_t)w + 1)
            cap *= 2;
        t->s = realloc(t->s, cap);
        ck_assert_ptr_nonnull(t->s);
        t->cap = cap;
    }
}

/* n copies of c. */
static void put_chars(text *t, char c, size_t n)
{
    put(t, "%s", "");
    if (t->len + n + 1 > t->cap) {
        t->cap = 2 * (t->len + n + 1);
        t->s = realloc(t->s, t->cap);
        ck_assert_ptr_nonnull(t->s);
    }
    memset(t->s + t->len, c, n);
    t->len += n;
    t->s[t->len] = '\0';
}

/* Load text; *status gets the error record's status and load_err its fields as the
 * command prints them (SOURCE:LINE:COL: text), so that a test reads the place. */
static char load_err[1024];
static void format_error(const spt_error *e)
{
    snprintf(load_err, sizeof load_err, "%s:%d:%d: %s", e->source, e->line, e->column,
             e->text);
}

static spt_model *load(const text *t, const char *name, int *status)
{
    spt_error e;
    spt_model *m = spt_load_model_text(t->s, t->len, name, &e);
    *status = e.status;
    format_error(&e);
    return m;
}

/* A pendulum that every generated model ends with, so that it is otherwise valid. */
static const char pendulum[] =
    "bodies:\n"
    "  - name: shaft\n"
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
    "  - name: bar\n"
    "    joint: {name: theta, parent: shaft, axis: [0, 1, 0]}\n"
    "    rod: {mass: 3, length: 1, direction: [0, 0, -1]}\n";

/* The spintol command, as check_cli.c runs it. */
static const char *spintol(void)
{
    const char *p = getenv("SPINTOL");
    return p && *p ? p : "build/spintol";
}

static char scratch[64];

static void setup(void)
{
    snprintf(scratch, sizeof scratch, "/tmp/spintol-hostile-XXXXXX");
    ck_assert_ptr_nonnull(mkdtemp(scratch));
}

static void teardown(void)
{
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", scratch);
    if (system(cmd) != 0)
        fprintf(stderr, "could not remove %s\n", scratch);
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    text t = {0};
    put(&t, "%s", "");
    char buf[65536];
    size_t got;
    while ((got = fread(buf, 1, sizeof buf, f)) > 0)
        put(&t, "%.*s", (int)got, buf);
    fclose(f);
    return t.s;
}

/* Run "PREFIX spintol ARGS >OUT 2>ERR" through the shell (prefix: e.g. a ulimit, or
 * ""); out: a file name, or NULL for a scratch file whose text *outp gets.  Returns the
 * exit status, or 128 + signal. */
static int run_full(const char *prefix, const char *args, const char *out, char **outp,
                    char **errp)
{
    char cmd[8192], o[128], e[128];
    snprintf(o, sizeof o, "%s/stdout", scratch);
    snprintf(e, sizeof e, "%s/stderr", scratch);
    snprintf(cmd, sizeof cmd, "%s %s %s >'%s' 2>'%s' </dev/null", prefix, spintol(), args,
             out ? out : o, e);
    int st = system(cmd);
    ck_assert_int_ne(st, -1);
    if (outp)
        *outp = out ? NULL : slurp(o);
    if (errp)
        *errp = slurp(e);
    unlink(o);
    unlink(e);
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

static int run(const char *args, char **out, char **err)
{
    return run_full("", args, NULL, out, err);
}

/* Write text to a scratch file; path gets its name. */
static void write_file(const char *name, const char *s, size_t len, char *path, size_t plen)
{
    snprintf(path, plen, "%s/%s", scratch, name);
    FILE *f = fopen(path, "wb");
    ck_assert_ptr_nonnull(f);
    ck_assert_uint_eq(fwrite(s, 1, len, f), len);
    ck_assert_int_eq(fclose(f), 0);
}

/* The field `name` of the last CSV row of out (NULL-terminated copy in a static). */
static const char *csv_field(const char *out, const char *name)
{
    static char value[512];
    const char *nl = strchr(out, '\n');
    ck_assert_ptr_nonnull(nl);
    const char *last = out + strlen(out) - 1; /* the final '\n' */
    while (last > nl && last[-1] != '\n')
        last--;
    int col = 0;
    for (const char *h = out; h < nl;) {
        size_t w = strcspn(h, ",\n");
        if (w == strlen(name) && strncmp(h, name, w) == 0) {
            const char *v = last;
            for (int c = 0; c < col; c++)
                v = strchr(v, ',') + 1;
            size_t vw = strcspn(v, ",\n");
            snprintf(value, sizeof value, "%.*s", (int)vw, v);
            return value;
        }
        h += w + 1;
        col++;
    }
    ck_abort_msg("no column %s", name);
    return NULL;
}

/* Does the binary run at all under this shell prefix (a ulimit -v)?  An ASan build
 * does not: its shadow memory is larger than any such limit. */
static int runs_under(const char *prefix)
{
    return run_full(prefix, "--help", NULL, NULL, NULL) == 0;
}

/* -------------------------------------------------------------- limits ---- */

/* `gravity: [[[...]]]` with `levels` brackets (200 KB for 100,000). */
static void nested(text *t, int levels)
{
    put(t, "gravity: ");
    put_chars(t, '[', (size_t)levels);
    put_chars(t, ']', (size_t)levels);
    put(t, "\n%s", pendulum);
}

/* 100,000 levels used to take libyaml's scanner quadratic time (23 s here); now the
 * 65th level is refused, where it opens, at once. */
START_TEST(test_nesting_deep)
{
    text t = {0};
    nested(&t, 100000);
    ck_assert_uint_gt(t.len, 200000);
    int status = 0;
    double t0 = now();
    spt_model *m = load(&t, "deep.yaml", &status);
    double took = now() - t0;
    ck_assert_ptr_null(m);
    ck_assert_int_eq(status, SPT_EMODEL);
    /* "gravity: " is 9 columns: the 64th '[' (the 65th collection) is column 73 */
    ck_assert_msg(strncmp(load_err, "deep.yaml:1:73: ", 16) == 0, "%s", load_err);
    ck_assert_ptr_nonnull(strstr(load_err, "nested more than 64"));
    ck_assert_msg(took < 1.0, "%g s", took);
    free(t.s);
}
END_TEST

/* 64 levels are allowed (the error is then gravity's own), 65 are not. */
START_TEST(test_nesting_boundary)
{
    text t = {0};
    nested(&t, SPT_MAX_DEPTH - 1); /* the top-level mapping is the first level */
    int status = 0;
    ck_assert_ptr_null(load(&t, "nest.yaml", &status));
    ck_assert_msg(strstr(load_err, "gravity: expected a list of 3 numbers"), "%s", load_err);
    free(t.s);
    t = (text){0};
    nested(&t, SPT_MAX_DEPTH);
    ck_assert_ptr_null(load(&t, "nest.yaml", &status));
    ck_assert_msg(strstr(load_err, "nested more than 64"), "%s", load_err);
    free(t.s);
    /* a valid model nested as deep as models are (mass list items) still loads */
    t = (text){0};
    put(&t, "bodies:\n  - name: bar\n    joint: {parent: ground, axis: [0, 1, 0]}\n"
            "    mass:\n      - point: {mass: 1, at: [0, 0, -1]}\n");
    spt_model *m = load(&t, "ok.yaml", &status);
    ck_assert_msg(m != NULL, "%s", load_err);
    spt_model_free(m);
    free(t.s);
}
END_TEST

/* A model followed by a comment up to `len` bytes. */
static void padded(text *t, size_t len)
{
    put(t, "%s#", pendulum);
    put_chars(t, 'x', len - t->len);
    ck_assert_uint_eq(t->len, len);
}

/* Text one byte beyond 16 MiB is refused, with the place of that byte; the library's
 * text entry keeps the same limit as its file entry. */
START_TEST(test_size_text)
{
    text t = {0};
    padded(&t, (size_t)SPT_MAX_FILE_BYTES + 1);
    int status = 0;
    double t0 = now();
    ck_assert_ptr_null(load(&t, "big.yaml", &status));
    ck_assert_msg(now() - t0 < 1.0, "%g s", now() - t0);
    ck_assert_int_eq(status, SPT_EMODEL);
    /* the pendulum is 6 lines: the comment is line 7, its '#' column 1 */
    char want[128];
    snprintf(want, sizeof want, "big.yaml:7:%ld: the model file is larger than 16777216 bytes",
             SPT_MAX_FILE_BYTES - (long)(sizeof pendulum - 1) + 1);
    ck_assert_msg(strncmp(load_err, want, strlen(want)) == 0, "%s\nwant %s", load_err, want);
    free(t.s);
}
END_TEST

/* /dev/zero used to be read until 8 GB; now it stops one byte past the limit. */
START_TEST(test_size_dev_zero)
{
    spt_error rec;
    double t0 = now();
    spt_model *m = spt_load_model("/dev/zero", &rec);
    double took = now() - t0;
    ck_assert_ptr_null(m);
    ck_assert_int_eq(rec.status, SPT_EMODEL);
    ck_assert_str_eq(rec.source, "/dev/zero");
    ck_assert_int_eq(rec.line, 1);
    ck_assert_int_eq(rec.column, 16777217);
    ck_assert_msg(took < 1.5, "%g s", took);
    /* and the command: exit 2, FILE:LINE:COL */
    char *out, *e;
    ck_assert_int_eq(run("check /dev/zero", &out, &e), 2);
    ck_assert_msg(strstr(e, "/dev/zero:1:16777217: the model file is larger"), "%s", e);
    ck_assert_str_eq(out, "");
    free(out);
    free(e);
}
END_TEST

/* Parameters with an anchor each, aliased in the bar's mass. */
static void anchored(text *t, int anchors)
{
    put(t, "parameters:\n");
    for (int i = 0; i < anchors; i++)
        put(t, "  p%d: &a%d %d\n", i, i, i + 1);
    put(t, "bodies:\n  - name: bar\n    joint: {parent: ground, axis: [0, 1, 0]}\n"
           "    point: {mass: *a0, at: [0, 0, -1]}\n");
}

START_TEST(test_anchors)
{
    text t = {0};
    anchored(&t, SPT_MAX_ANCHORS);
    int status = 0;
    spt_model *m = load(&t, "a.yaml", &status);
    ck_assert_msg(m != NULL, "%s", load_err);
    ck_assert_int_eq(spt_nparam(m), SPT_MAX_ANCHORS + 1);
    spt_model_free(m);
    free(t.s);
    t = (text){0};
    anchored(&t, SPT_MAX_ANCHORS + 1);
    ck_assert_ptr_null(load(&t, "a.yaml", &status));
    /* the 1025th anchor: line 1 + 1025, column 9 ("  p1024: &a1024") */
    ck_assert_msg(strncmp(load_err, "a.yaml:1026:10: more than 1024 YAML anchors", 43) == 0,
                  "%s", load_err);
    free(t.s);
}
END_TEST

START_TEST(test_aliases)
{
    for (int over = 0; over <= 1; over++) {
        text t = {0};
        put(&t, "%sx: &a 1\ny: [*a", pendulum);
        size_t from = t.len, n = SPT_MAX_ALIASES + over - 1;
        put_chars(&t, ',', 3 * n); /* then ",*a" n times */
        for (size_t i = 0; i < n; i++)
            memcpy(t.s + from + 3 * i, ",*a", 3);
        put(&t, "]\n");
        int status = 0;
        ck_assert_ptr_null(load(&t, "b.yaml", &status)); /* x and y are no model keys */
        if (over)
            ck_assert_msg(strstr(load_err, "more than 65536 YAML aliases"), "%s", load_err);
        else
            ck_assert_msg(strstr(load_err, "unknown key 'x'"), "%s", load_err);
        free(t.s);
    }
}
END_TEST

/* Nine levels of ten aliases each: 10^9 nodes from 400 bytes. */
START_TEST(test_alias_expansion)
{
    text t = {0};
    put(&t, "%sl0: &l0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n", pendulum);
    for (int k = 1; k <= 9; k++) {
        put(&t, "l%d: &l%d [", k, k);
        for (int i = 0; i < 10; i++)
            put(&t, "%s*l%d", i ? ", " : "", k - 1);
        put(&t, "]\n");
    }
    int status = 0;
    double t0 = now();
    ck_assert_ptr_null(load(&t, "bomb.yaml", &status));
    ck_assert_msg(now() - t0 < 1.0, "%g s", now() - t0);
    ck_assert_msg(strstr(load_err, "more than 4194304 YAML nodes"), "%s", load_err);
    free(t.s);
    /* aliases as a model uses them: one mass list for three bodies */
    t = (text){0};
    put(&t, "bodies:\n"
            "  - name: a\n    joint: {parent: ground, axis: [0, 1, 0]}\n"
            "    mass: &tip [{point: {mass: 1, at: [0, 0, -1]}}, {rod: {mass: 2, length: 1, "
            "direction: [0, 0, -1]}}]\n"
            "  - name: b\n    joint: {parent: a, axis: [0, 1, 0]}\n    mass: *tip\n"
            "  - name: c\n    joint: {parent: b, axis: [0, 1, 0]}\n    mass: *tip\n");
    spt_model *m = load(&t, "tip.yaml", &status);
    ck_assert_msg(m != NULL, "%s", load_err);
    ck_assert_int_eq(spt_nbody(m), 3);
    spt_model_free(m);
    free(t.s);
}
END_TEST

/* -------------------------------------------------- linear-time loading ---- */

/* Seconds to load the model gen(n) builds, best of reps. */
static double load_time(void (*gen)(text *, int), int n, int reps)
{
    text t = {0};
    gen(&t, n);
    double best = INFINITY;
    for (int r = 0; r < reps; r++) {
        int status = 0;
        double t0 = now();
        spt_model *m = load(&t, "gen.yaml", &status);
        double took = now() - t0;
        ck_assert_msg(m != NULL, "%s", load_err);
        spt_model_free(m);
        best = fmin(best, took);
    }
    free(t.s);
    return best;
}

/* Ratios, not seconds (the machine and the sanitizers change the seconds): sixteen
 * times the size may cost at most 100 times the time; linear is 16 (up to twice that
 * where caches and fresh pages run out), quadratic 256.  The best of several runs, and
 * a bound well below quadratic and well above linear, because the 2-core machine is
 * shared and a millisecond-long load is noisy. */
#define GROWTH 16
#define MAX_RATIO 100.0
static void assert_ratio(const char *what, int n, double small, double big)
{
    ck_assert_msg(big <= MAX_RATIO * fmax(small, 1e-3), "%s: %d take %.3g s, %d take %.3g s "
                  "(x%.1f)", what, n, small, GROWTH * n, big, big / fmax(small, 1e-3));
}

static void assert_linear(const char *what, void (*gen)(text *, int), int n)
{
    double small = load_time(gen, n, 5), big = load_time(gen, GROWTH * n, 3);
    assert_ratio(what, n, small, big);
}

static void many_params(text *t, int n)
{
    put(t, "parameters:\n");
    for (int i = 0; i < n; i++)
        put(t, "  p%d: %d\n", i, i + 1);
    /* each used once, as a model would: a long sum of them */
    put(t, "bodies:\n  - name: bar\n    joint: {parent: ground, axis: [0, 1, 0]}\n"
           "    point: {mass: p%d + p0, at: [0, 0, -1]}\n", n - 1);
}

/* 40,000 parameters took 6 s and 100,000 over 2 min (linear name look-ups). */
START_TEST(test_linear_parameters)
{
    assert_linear("parameters", many_params, 500);
}
END_TEST

static void many_masses(text *t, int n)
{
    put(t, "parameters: {m: 1, L: 1}\nbodies:\n  - name: bar\n"
           "    joint: {parent: ground, axis: [0, 1, 0]}\n    mass:\n");
    for (int i = 0; i < n; i++)
        put(t, "      - point: {mass: m/%d, at: [0, %d*L, -L]}\n", i + 1, i);
}

/* Every field's check used to evaluate the whole tape before it. */
START_TEST(test_linear_masses)
{
    assert_linear("mass elements", many_masses, 400);
}
END_TEST

static void many_correlations(text *t, int n)
{
    put(t, "parameters:\n");
    for (int i = 0; i < 2 * n; i++)
        put(t, "  p%d: %d\n", i, i + 1);
    put(t, "%stolerances:\n", pendulum);
    for (int i = 0; i < 2 * n; i++)
        put(t, "  p%d: 1%%\n", i);
    put(t, "correlation:\n");
    for (int i = 0; i < n; i++)
        put(t, "  - [p%d, p%d, 0.5]\n", 2 * i, 2 * i + 1);
}

/* 2,000 correlations took 62 s: an eigen-decomposition of the whole matrix. */
START_TEST(test_linear_correlations)
{
    assert_linear("correlations", many_correlations, 25);
}
END_TEST

/* A chain of n free joints built through the API, each with a long placement, so that
 * the tape is large: spt_data_create (the joints' initial values) used to evaluate the
 * tape up to each joint. */
static double chain_time(int n)
{
    spt_model *m = spt_model_create();
    ck_assert_int_gt(spt_param(m, "L", 1.0), 0);
    int parent = SPT_GROUND;
    for (int i = 0; i < n; i++) {
        char name[32], at[1024];
        snprintf(name, sizeof name, "b%d", i);
        int len = snprintf(at, sizeof at, "-L*(1 + 0*%d", i);
        for (int k = 0; k < 100; k++) /* about 300 nodes */
            len += snprintf(at + len, sizeof at - (size_t)len, " + 0*L");
        snprintf(at + len, sizeof at - (size_t)len, ")");
        spt_joint j;
        spt_joint_init(&j);
        j.name = name;
        j.parent = parent;
        j.at[2] = spt_parse(m, at, NULL);
        j.initial = spt_parse(m, "0.01*L", NULL);
        j.axis[1] = SPT_ONE, j.axis[2] = SPT_ZERO;
        ck_assert_int_ge(j.at[2], 0);
        parent = spt_body_add(m, name, &j);
        ck_assert_int_gt(parent, 0);
        spt_expr at0[3] = {SPT_ZERO, SPT_ZERO, j.at[2]};
        ck_assert_int_eq(spt_add_point(m, parent, SPT_ONE, at0), SPT_OK);
    }
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    double best = INFINITY;
    for (int r = 0; r < 2; r++) {
        double t0 = now();
        spt_data *d = spt_data_create(m);
        best = fmin(best, now() - t0);
        ck_assert_ptr_nonnull(d);
        ck_assert_double_eq(spt_q(d)[n - 1], 0.01);
        spt_data_free(d);
    }
    spt_model_free(m);
    return best;
}

/* Built with a sanitizer, whose allocator touches (and shadows) every byte calloc gives. */
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define UNDER_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define UNDER_SANITIZER 1
#endif
#endif

START_TEST(test_linear_workspace)
{
    /* the workspace is n² bytes, but calloc'ed and not touched here: linear time, where
     * the allocator hands out untouched zero pages (not under a sanitizer, whose
     * allocator writes every byte: quadratic there by design) */
#ifdef UNDER_SANITIZER
    fprintf(stderr, "test_linear_workspace: skipped (a sanitizer build touches calloc'ed "
            "memory)\n");
    return;
#endif
    assert_ratio("free joints", 128, chain_time(128), chain_time(GROWTH * 128));
}
END_TEST

/* check on n tolerances: it used to factor the n x n correlation matrix (cubic). */
static double check_time(int n, int reps)
{
    text t = {0};
    put(&t, "parameters:\n");
    for (int i = 0; i < n; i++)
        put(&t, "  p%d: %d\n", i, i + 1);
    put(&t, "%stolerances:\n", pendulum);
    for (int i = 0; i < n; i++)
        put(&t, "  p%d: 1%%\n", i);
    char path[256], args[300];
    write_file("tols.yaml", t.s, t.len, path, sizeof path);
    free(t.s);
    snprintf(args, sizeof args, "check %s", path);
    double best = INFINITY;
    for (int r = 0; r < reps; r++) {
        double t0 = now();
        char *out;
        ck_assert_int_eq(run(args, &out, NULL), 0);
        best = fmin(best, now() - t0);
        ck_assert_ptr_nonnull(strstr(out, "correlations: none"));
        free(out);
    }
    return best;
}

START_TEST(test_linear_check_tolerances)
{
    assert_ratio("check on tolerances", 75, check_time(75, 3), check_time(GROWTH * 75, 2));
}
END_TEST

/* ----------------------------------------------------------- workspace ---- */

/* n free joints on the ground, built through the API (fast at any n). */
static spt_model *star(int n)
{
    spt_model *m = spt_model_create();
    for (int i = 0; i < n; i++) {
        char name[32];
        snprintf(name, sizeof name, "b%d", i);
        spt_joint j;
        spt_joint_init(&j);
        j.name = name;
        ck_assert_int_gt(spt_body_add(m, name, &j), 0);
    }
    ck_assert_int_eq(spt_model_finalize(m), SPT_OK);
    return m;
}

/* 9,000 free joints need seven 9000 x 9000 matrices and the full problem's 18000 x 18000
 * ones, about 22 GB: refused before anything is allocated, instead of an hour of paging.
 * The estimate covers at least those blocks (56 n^2 + 216 n^2 bytes). */
START_TEST(test_workspace_refused)
{
    spt_model *m = star(9000);
    double bytes = spt_workspace_bytes(m);
    ck_assert_msg(bytes >= 272.0 * 9000 * 9000 && bytes > (double)SPT_MAX_WORKSPACE, "%g",
                  bytes);
    double t0 = now();
    ck_assert_ptr_null(spt_data_create(m));
    ck_assert_msg(now() - t0 < 0.5, "%g s", now() - t0);
    spt_model_free(m);
    m = star(100);
    bytes = spt_workspace_bytes(m);
    ck_assert(bytes >= 272.0 * 100 * 100 && bytes < 1e7);
    spt_data *d = spt_data_create(m);
    ck_assert_ptr_nonnull(d);
    spt_data_free(d);
    spt_model_free(m);
    ck_assert_double_eq(spt_workspace_bytes(NULL), 0);
}
END_TEST

/* The command says so, with the estimate, and exits 2; check first of all. */
START_TEST(test_workspace_refused_cli)
{
    text t = {0};
    put(&t, "bodies:\n");
    for (int i = 0; i < 9000; i++)
        put(&t, "  - {name: b%d, joint: {parent: ground}}\n", i);
    char path[256], args[300], *out, *err;
    write_file("star.yaml", t.s, t.len, path, sizeof path);
    free(t.s);
    const char *cmds[] = {"check %s", "modes %s --omega 1"};
    for (int c = 0; c < 2; c++) {
        snprintf(args, sizeof args, cmds[c], path);
        ck_assert_int_eq(run(args, &out, &err), 2);
        ck_assert_msg(strstr(err, "too large for the dense solvers: 9000 free joints need a "
                              "workspace of about 23.1 GiB"), "%s", err);
        ck_assert_str_eq(out, "");
        free(out);
        free(err);
    }
    /* a model that fits shows what it needs */
    ck_assert_int_eq(run("check examples/double_pendulum.yaml", &out, NULL), 0);
    ck_assert_msg(strstr(out, "workspace per solve: "), "%s", out);
    free(out);
}
END_TEST

/* -------------------------------------------------------------- output ---- */

/* Every command's data goes to stdout; a full disk there is exit 1 and a message, not
 * a silent 0. */
START_TEST(test_stdout_full)
{
    const char *cmds[] = {
        "--help",
        "help modes",
        "check --help",
        "check examples/double_pendulum.yaml",
        "modes examples/simple_pendulum.yaml --omega 1",
        "modes examples/simple_pendulum.yaml --omega 1 --csv",
        "sens examples/simple_pendulum.yaml --omega 1",
        "critical examples/simple_pendulum.yaml --omega 0:5",
        "sweep examples/simple_pendulum.yaml --omega 0:1:0.5",
    };
    for (size_t i = 0; i < sizeof cmds / sizeof *cmds; i++) {
        char *err;
        int rc = run_full("", cmds[i], "/dev/full", NULL, &err);
        ck_assert_msg(rc == 1, "'%s' > /dev/full: exit %d", cmds[i], rc);
        ck_assert_msg(strstr(err, "cannot write the output: No space left on device"),
                      "'%s': %s", cmds[i], err);
        free(err);
    }
}
END_TEST

/* -o over an existing file keeps its mode (600 stays 600). */
START_TEST(test_output_mode_kept)
{
    char path[256], args[400];
    const mode_t modes[] = {0600, 0640, 0604};
    for (size_t i = 0; i < sizeof modes / sizeof *modes; i++) {
        write_file("out.csv", "old\n", 4, path, sizeof path);
        ck_assert_int_eq(chmod(path, modes[i]), 0);
        snprintf(args, sizeof args, "sweep examples/simple_pendulum.yaml --omega 0:1:0.5 -o %s",
                 path);
        ck_assert_int_eq(run(args, NULL, NULL), 0);
        struct stat st;
        ck_assert_int_eq(stat(path, &st), 0);
        ck_assert_msg((st.st_mode & 07777) == modes[i], "mode %o, expected %o",
                      (unsigned)(st.st_mode & 07777), (unsigned)modes[i]);
        char *s = slurp(path);
        ck_assert(strncmp(s, "Omega,", 6) == 0);
        free(s);
    }
}
END_TEST

/* No FILE.tmpXXXXXX stays behind in the scratch directory. */
static void assert_no_temp(void)
{
    char cmd[256];
    snprintf(cmd, sizeof cmd, "ls '%s' | grep -q tmp", scratch);
    ck_assert_msg(system(cmd) != 0, "a temporary file is left in %s", scratch);
}

/* --threads 100000 used to reach libgomp, which killed the process and left the
 * temporary file; the count is now checked first. */
START_TEST(test_threads)
{
    char args[400], *err;
    const char *bad[] = {"100000", "1025", "-1", "2x"};
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        snprintf(args, sizeof args, "sweep examples/simple_pendulum.yaml --omega 1:1:1 --mc 10 "
                 "--threads %s -o %s/out.csv", bad[i], scratch);
        ck_assert_int_eq(run(args, NULL, &err), 1);
        ck_assert_msg(strstr(err, "--threads"), "%s", err);
        free(err);
    }
    assert_no_temp();
    snprintf(args, sizeof args, "%s/out.csv", scratch);
    ck_assert_int_ne(access(args, F_OK), 0);
    /* and the library */
    spt_model *m = star(1);
    spt_data *d = spt_data_create(m);
    spt_stats *w = spt_stats_create(m);
    spt_tolerance t = {.param = 0, .tol = 0.01};
    spt_mc_options o;
    spt_mc_default_options(&o);
    o.threads = SPT_MAX_THREADS + 1;
    double mean[1], std[1];
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, &t, NULL, &o, mean, std, NULL, NULL, NULL, NULL),
                     SPT_EINVAL);
    ck_assert_ptr_nonnull(strstr(spt_stats_error(w)->text, "threads"));
    /* a sample count whose results wrap around size_t: refused, not a heap overflow */
    o.threads = 1;
    o.samples = LONG_MAX / 4;
    ck_assert_int_eq(spt_monte_carlo(w, d, 1, &t, NULL, &o, mean, std, NULL, NULL, NULL, NULL),
                     SPT_EINVAL);
    spt_stats_free(w);
    spt_data_free(d);
    spt_model_free(m);
}
END_TEST

/* libgomp exits the process when it cannot start its threads (here: an address-space
 * limit below 1024 stacks); the temporary file goes all the same. */
START_TEST(test_temp_removed_at_exit)
{
    const char *limit = "ulimit -v 1000000; OMP_STACKSIZE=8M";
    if (!runs_under(limit)) {
        fprintf(stderr, "test_temp_removed_at_exit: skipped (the binary does not run under "
                "ulimit -v: a sanitizer build)\n");
        return;
    }
    char args[400], *err;
    snprintf(args, sizeof args, "sweep examples/simple_pendulum.yaml --omega 1:1:1 --mc 3000 "
             "--threads 1024 -o %s/out.csv", scratch);
    int rc = run_full(limit, args, NULL, NULL, &err);
    ck_assert_msg(rc != 0, "exit %d: %s", rc, err);
    free(err);
    assert_no_temp();
}
END_TEST

/* A crash (SIGSEGV, SIGBUS, SIGFPE, SIGILL) and abort() are ways out too. */
START_TEST(test_temp_removed_on_crash)
{
    char root[1024], bin[2048];
    ck_assert_ptr_nonnull(getcwd(root, sizeof root));
    if (spintol()[0] == '/')
        snprintf(bin, sizeof bin, "%s", spintol());
    else
        snprintf(bin, sizeof bin, "%s/%s", root, spintol());
    const char *sigs[] = {"SEGV", "ABRT", "FPE"};
    for (size_t i = 0; i < sizeof sigs / sizeof *sigs; i++) {
        /* a long sweep; once its temporary exists, the signal */
        char cmd[4096];
        snprintf(cmd, sizeof cmd,
                 "(cd '%s' && { '%s' sweep '%s/examples/simple_pendulum.yaml' --omega "
                 "0:6:0.00001 --tol L=1%% -o out.csv 2>/dev/null & pid=$!; n=0; "
                 "while ! ls out.csv.tmp* >/dev/null 2>&1 && [ $n -lt 250 ]; do "
                 "sleep 0.02; n=$((n+1)); done; kill -%s $pid; wait $pid; echo $? >rc; }) "
                 "2>/dev/null",
                 scratch, bin, root, sigs[i]);
        ck_assert_int_ne(system(cmd), -1);
        char path[256];
        snprintf(path, sizeof path, "%s/rc", scratch);
        char *rc = slurp(path);
        ck_assert_ptr_nonnull(rc);
        ck_assert_msg(atoi(rc) != 0, "SIG%s: exit %s", sigs[i], rc);
        free(rc);
        unlink(path);
        assert_no_temp();
        snprintf(path, sizeof path, "%s/out.csv", scratch);
        ck_assert_msg(access(path, F_OK) != 0, "SIG%s: out.csv exists", sigs[i]);
    }
}
END_TEST

/* ------------------------------------------------------ out-of-range options ---- */

START_TEST(test_no_silent_clamps)
{
    const char *bad[] = {
        "critical examples/simple_pendulum.yaml --omega 0:5 --steps 1000000000000",
        "critical examples/simple_pendulum.yaml --omega 0:5 --steps 1000001",
        "critical examples/simple_pendulum.yaml --omega 0:5 --steps 99999999999999999999999",
        "sweep examples/simple_pendulum.yaml --omega 1:1:1 --mc 10 --seed -1",
        "sweep examples/simple_pendulum.yaml --omega 1:1:1 --mc 10 --seed 18446744073709551616",
        "sweep examples/simple_pendulum.yaml --omega 1:1:1 --mc 10 --seed 99999999999999999999999",
        "sweep examples/simple_pendulum.yaml --omega 1:1:1 --mc 10 --seed ' 5'",
        "sweep examples/simple_pendulum.yaml --omega 1:1:1 --mc 1000000001",
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        char *out, *err;
        int rc = run(bad[i], &out, &err);
        ck_assert_msg(rc == 1, "'%s': exit %d", bad[i], rc);
        ck_assert_msg(strstr(err, "--steps") || strstr(err, "--seed") || strstr(err, "--mc"),
                      "'%s': %s", bad[i], err);
        ck_assert_str_eq(out, "");
        free(out);
        free(err);
    }
    /* the largest seed is a seed */
    char *out;
    ck_assert_int_eq(run("sweep examples/simple_pendulum.yaml --omega 1:1:1 --mc 10 "
                         "--seed 18446744073709551615", &out, NULL), 0);
    ck_assert_str_eq(csv_field(out, "status"), "ok");
    free(out);
}
END_TEST

/* ------------------------------------------------------- words that fit ---- */

/* A slider whose spring the spin overcomes at 1 rad/s: no equilibrium at 2. */
static const char slider[] =
    "parameters: {m: 1, k: 1}\n"
    "bodies:\n"
    "  - name: shaft\n"
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
    "  - name: slider\n"
    "    joint: {name: r, type: prismatic, parent: shaft, axis: [1, 0, 0], stiffness: k}\n"
    "    point: {mass: m}\n";

START_TEST(test_critical_stopped)
{
    char path[256], args[300], *out, *err;
    write_file("slider.yaml", slider, sizeof slider - 1, path, sizeof path);
    snprintf(args, sizeof args, "critical %s --omega 2:3", path);
    ck_assert_int_eq(run(args, &out, &err), 3);
    ck_assert_msg(!strstr(out, "none in this range"), "%s", out);
    ck_assert_msg(strstr(out, "search stopped"), "%s", out);
    ck_assert_msg(strstr(err, "could not start") && strstr(err, "Omega = 2"), "%s", err);
    free(out);
    free(err);
    /* from rest it finds the instability at 1 rad/s and has nothing else to say */
    snprintf(args, sizeof args, "critical %s --omega 0:3", path);
    ck_assert_int_eq(run(args, &out, NULL), 0);
    ck_assert_ptr_nonnull(strstr(out, "instability"));
    free(out);
}
END_TEST

/* One tolerance of ±45 %: not "several tolerances". */
START_TEST(test_quadrature_words)
{
    char *out, *err;
    ck_assert_int_eq(run("sweep examples/simple_pendulum.yaml --omega 0:0:1 --tol L=45% "
                         "--quadrature 8", &out, &err), 0);
    ck_assert_str_eq(csv_field(out, "status"), "quadrature not converged");
    ck_assert_str_eq(csv_field(out, "quad_std1"), "");
    ck_assert_msg(!strstr(err, "several"), "%s", err);
    ck_assert_msg(strstr(err, "tolerance on 'L'") && strstr(err, "8 and 15 nodes disagree"),
                  "%s", err);
    free(out);
    free(err);
}
END_TEST

/* Finite values whose products overflow are an overflow, not a mass matrix that is
 * not positive definite; an axis of 1e300 is just an axis. */
START_TEST(test_overflow_words)
{
    char *out, *err, path[256], args[300];
    ck_assert_int_eq(run("modes examples/simple_pendulum.yaml --omega 1 --set L=1e308", &out,
                         &err), 2);
    ck_assert_msg(strstr(err, "body 'bar'") && strstr(err, "overflow"), "%s", err);
    ck_assert_msg(!strstr(err, "positive definite"), "%s", err);
    free(out);
    free(err);
    /* the same from the file */
    char *model = slurp("examples/simple_pendulum.yaml");
    char *at = strstr(model, "L: 1 ");
    ck_assert_ptr_nonnull(at);
    text t = {0};
    put(&t, "%.*sL: 1e308%s", (int)(at - model), model, at + 4);
    write_file("bigL.yaml", t.s, t.len, path, sizeof path);
    snprintf(args, sizeof args, "modes %s --omega 1", path);
    ck_assert_int_eq(run(args, &out, &err), 2);
    ck_assert_msg(strstr(err, "overflow") && !strstr(err, "positive definite"), "%s", err);
    free(out);
    free(err);
    free(t.s);
    /* axis [0, 1e300, 1e300] is the axis [0, 1, 1] */
    char freq[2][64];
    const char *axes[2] = {"[0, 1e300, 1e300]", "[0, 1, 1]"};
    for (int k = 0; k < 2; k++) {
        at = strstr(model, "axis: [0, 1, 0]");
        ck_assert_ptr_nonnull(at);
        t = (text){0};
        put(&t, "%.*saxis: %s%s", (int)(at - model), model, axes[k], at + 15);
        write_file("axis.yaml", t.s, t.len, path, sizeof path);
        free(t.s);
        snprintf(args, sizeof args, "modes %s --omega 1 --csv", path);
        ck_assert_int_eq(run(args, &out, &err), 0);
        snprintf(freq[k], sizeof freq[k], "%s", csv_field(out, "freq"));
        free(out);
        free(err);
    }
    ck_assert_str_eq(freq[0], freq[1]);
    ck_assert_double_gt(strtod(freq[0], NULL), 1);
    free(model);
}
END_TEST

/* --tol L=1e200: a std of 7e199 is a number, not "zero frequency?"; 1e308 overflows,
 * and the status says that. */
START_TEST(test_tolerance_overflow_words)
{
    char *out;
    ck_assert_int_eq(run("sweep examples/simple_pendulum.yaml --omega 1:1:1 --tol L=1e200",
                         &out, NULL), 0);
    ck_assert_str_eq(csv_field(out, "status"), "ok");
    double dw = strtod(csv_field(out, "dfreq1/dL"), NULL);
    double sd = strtod(csv_field(out, "std1"), NULL);
    ck_assert_double_rel(sd, fabs(dw) * 1e200 / 3, 1e-12);
    free(out);
    char *err;
    ck_assert_int_eq(run("sweep examples/simple_pendulum.yaml --omega 1:1:1 --tol L=1e308",
                         &out, &err), 3);
    const char *status = csv_field(out, "status");
    ck_assert_msg(strstr(status, "overflow") && !strstr(status, "zero frequency"), "%s",
                  status);
    ck_assert_msg(strstr(err, "overflow"), "%s", err);
    ck_assert_double_gt(strtod(csv_field(out, "freq1"), NULL), 3); /* still there */
    free(out);
    free(err);
}
END_TEST

/* Out of memory is exit 4 and says so, not 3 ("numerical failure"). */
START_TEST(test_out_of_memory)
{
    const char *limit = "ulimit -v 600000;";
    if (!runs_under(limit)) {
        fprintf(stderr, "test_out_of_memory: skipped (the binary does not run under ulimit "
                "-v: a sanitizer build)\n");
        return;
    }
    char *out, *err;
    /* 10^8 samples keep 1.3 GB of results */
    int rc = run_full(limit, "sweep examples/simple_pendulum.yaml --omega 1:1:1 --tol L=1% "
                      "--mc 100000000", NULL, &out, &err);
    ck_assert_msg(rc == 4, "exit %d: %s", rc, err);
    ck_assert_msg(strstr(err, "out of memory"), "%s", err);
    free(out);
    free(err);
}
END_TEST

/* ---------------------------------------------------------- correlations ---- */

static const char corr_model[] =
    "parameters: {m: 3, L1: 1, L2: 1}\n"
    "bodies:\n"
    "  - name: shaft\n"
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"
    "  - name: bar1\n"
    "    joint: {name: theta1, parent: shaft, axis: [0, 1, 0]}\n"
    "    rod: {mass: m, length: L1, direction: [0, 0, -1]}\n"
    "  - name: bar2\n"
    "    joint: {name: theta2, parent: bar1, at: [0, 0, -L1], axis: [0, 1, 0]}\n"
    "    rod: {mass: m, length: L2, direction: [0, 0, -1]}\n"
    "tolerances: {L1: 3%, m: 1%}\n"
    "correlation:\n";

/* A correlation with a parameter that has no tolerance used to be accepted and ignored. */
START_TEST(test_correlation_needs_tolerance)
{
    text t = {0};
    put(&t, "%s  - [L1, m, 0.5]\n  - [L1, L2, 0.6]\n", corr_model);
    int status = 0;
    ck_assert_ptr_null(load(&t, "c.yaml", &status));
    ck_assert_int_eq(status, SPT_EMODEL);
    /* line 14, column 10: the L2 of "  - [L1, L2, 0.6]" */
    ck_assert_msg(strncmp(load_err, "c.yaml:14:10: correlation of 'L2', which has no tolerance",
                          57) == 0, "%s", load_err);
    char path[256], args[300], *out, *err;
    write_file("c.yaml", t.s, t.len, path, sizeof path);
    snprintf(args, sizeof args, "check %s", path);
    ck_assert_int_eq(run(args, &out, &err), 2);
    ck_assert_msg(strstr(err, "c.yaml:14:10: correlation of 'L2'"), "%s", err);
    free(out);
    free(err);
    free(t.s);
    /* the API: checked at finalize, at the location set before the call */
    spt_model *m = spt_model_create();
    int a = spt_param(m, "a", 1), b = spt_param(m, "b", 2);
    ck_assert(a > 0 && b > 0);
    spt_tolerance ta = {.param = spt_param_index(m, "a"), .tol = 0.1};
    ck_assert_int_eq(spt_add_tolerance(m, &ta), SPT_OK);
    spt_set_location(m, 7, 3);
    ck_assert_int_eq(spt_add_correlation(m, ta.param, spt_param_index(m, "b"), 0.5), SPT_OK);
    spt_joint j;
    spt_joint_init(&j);
    j.name = "q";
    ck_assert_int_gt(spt_body_add(m, "bar", &j), 0);
    ck_assert_int_eq(spt_model_finalize(m), SPT_EMODEL);
    int line, col;
    spt_model_error_location(m, &line, &col);
    ck_assert_int_eq(line, 7);
    ck_assert_int_eq(col, 3);
    ck_assert_msg(strstr(spt_model_error(m), "'b' has no tolerance"), "%s", spt_model_error(m));
    spt_model_free(m);
}
END_TEST

/* check lists the correlations, one per pair (the last rho of a pair given twice). */
START_TEST(test_check_lists_correlations)
{
    text t = {0};
    put(&t, "%s  - [L1, m, 0.5]\n  - [m, L1, -0.25]\n", corr_model);
    int status = 0;
    spt_model *m = load(&t, "c.yaml", &status);
    ck_assert_msg(m != NULL, "%s", load_err);
    ck_assert_int_eq(spt_ncorrelation(m), 1);
    int a, b;
    double rho;
    ck_assert_int_eq(spt_correlation_at(m, 0, &a, &b, &rho), SPT_OK);
    ck_assert_str_eq(spt_param_name(m, a), "L1");
    ck_assert_str_eq(spt_param_name(m, b), "m");
    ck_assert_double_eq(rho, -0.25);
    ck_assert_int_eq(spt_correlation_at(m, 1, NULL, NULL, NULL), SPT_EINVAL);
    spt_model_free(m);
    char path[256], args[300], *out;
    write_file("c.yaml", t.s, t.len, path, sizeof path);
    free(t.s);
    snprintf(args, sizeof args, "check %s", path);
    ck_assert_int_eq(run(args, &out, NULL), 0);
    ck_assert_msg(strstr(out, "correlations (1):\n  L1 m rho = -0.25\n"), "%s", out);
    free(out);
}
END_TEST

/* More than SPT_MAX_CORRELATED tolerances in one group is refused (its check is cubic);
 * the same number in pairs is fine. */
START_TEST(test_correlated_group)
{
    text t = {0};
    int n = SPT_MAX_CORRELATED + 1;
    put(&t, "parameters:\n");
    for (int i = 0; i < n; i++)
        put(&t, "  p%d: 1\n", i);
    put(&t, "%stolerances:\n", pendulum);
    for (int i = 0; i < n; i++)
        put(&t, "  p%d: 1%%\n", i);
    put(&t, "correlation:\n");
    for (int i = 0; i + 1 < n; i++)
        put(&t, "  - [p%d, p%d, 0.1]\n", i, i + 1);
    int status = 0;
    double t0 = now();
    ck_assert_ptr_null(load(&t, "g.yaml", &status));
    ck_assert_msg(now() - t0 < 1.5, "%g s", now() - t0);
    ck_assert_msg(strstr(load_err, "1001 tolerances are linked by correlations into one group"),
                  "%s", load_err);
    free(t.s);
}
END_TEST

/* The group-by-group check says what the whole matrix says: random pairs (some given
 * twice) over up to 10 tolerances, against the smallest eigenvalue of the full matrix. */
START_TEST(test_correlation_groups_agree)
{
    unsigned seed = 2385;
    int both[2] = {0, 0};
    for (int trial = 0; trial < 600; trial++) {
        int ntol = 2 + (int)(rand_r(&seed) % 9), npair = (int)(rand_r(&seed) % 12);
        spt_model *m = spt_model_create();
        double R[100];
        int p[10];
        for (int i = 0; i < ntol * ntol; i++)
            R[i] = i % (ntol + 1) == 0;
        for (int i = 0; i < ntol; i++) {
            char name[16];
            snprintf(name, sizeof name, "p%d", i);
            ck_assert_int_gt(spt_param(m, name, 1.0 + i), 0);
            p[i] = spt_param_index(m, name);
            spt_tolerance t = {.param = p[i], .tol = 0.1};
            ck_assert_int_eq(spt_add_tolerance(m, &t), SPT_OK);
        }
        for (int c = 0; c < npair; c++) {
            int a = (int)(rand_r(&seed) % (unsigned)ntol), b = (int)(rand_r(&seed) % (unsigned)ntol);
            double rho = ((int)(rand_r(&seed) % 2001) - 1000) / 1000.0;
            if (a != b && spt_add_correlation(m, p[a], p[b], rho) == SPT_OK)
                R[a + ntol * b] = R[b + ntol * a] = rho;
        }
        spt_joint j;
        spt_joint_init(&j);
        j.name = "q";
        ck_assert_int_gt(spt_body_add(m, "bar", &j), 0);
        int status = spt_model_finalize(m);
        double w[10];
        ck_assert_int_eq(LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'U', ntol, R, ntol, w), 0);
        ck_assert_msg((status == SPT_OK) == (w[0] >= -1e-10), "trial %d: status %d, smallest "
                      "eigenvalue %g", trial, status, w[0]);
        both[status == SPT_OK]++;
        spt_model_free(m);
    }
    ck_assert(both[0] > 100 && both[1] > 100); /* both verdicts were tried */
}
END_TEST

/* ----------------------------------------------------------------- check ---- */

/* A chain 100 deep: the indentation stops growing at 32 levels (a chain of n bodies
 * printed n²/2 spaces), and the level is said instead. */
START_TEST(test_check_deep_chain)
{
    text t = {0};
    put(&t, "bodies:\n  - {name: b0, joint: {parent: ground}}\n");
    for (int i = 1; i < 100; i++)
        put(&t, "  - {name: b%d, joint: {type: fixed, parent: b%d}}\n", i, i - 1);
    char path[256], args[300], *out;
    write_file("chain.yaml", t.s, t.len, path, sizeof path);
    free(t.s);
    snprintf(args, sizeof args, "check %s", path);
    ck_assert_int_eq(run(args, &out, NULL), 0);
    char want[128];
    snprintf(want, sizeof want, "\n  %*sb99  <- joint b99 (fixed, fixed)  [level 100]\n", 64, "");
    ck_assert_msg(strstr(out, want), "%s", out);
    ck_assert_ptr_nonnull(strstr(out, "\n      b1  <- joint b1 (fixed, fixed)\n"));
    ck_assert_ptr_nonnull(strstr(out, "\n    b0  <- joint b0 (revolute, free, q1)\n"));
    free(out);
}
END_TEST

Suite *hostile_suite(void)
{
    Suite *s = suite_create("hostile");
    TCase *limits = tcase_create("limits");
    tcase_set_timeout(limits, 30);
    tcase_add_checked_fixture(limits, setup, teardown);
    tcase_add_test(limits, test_nesting_deep);
    tcase_add_test(limits, test_nesting_boundary);
    tcase_add_test(limits, test_size_text);
    tcase_add_test(limits, test_size_dev_zero);
    tcase_add_test(limits, test_anchors);
    tcase_add_test(limits, test_aliases);
    tcase_add_test(limits, test_alias_expansion);
    suite_add_tcase(s, limits);

    TCase *linear = tcase_create("linear");
    tcase_set_timeout(linear, 120);
    tcase_add_checked_fixture(linear, setup, teardown);
    tcase_add_test(linear, test_linear_parameters);
    tcase_add_test(linear, test_linear_masses);
    tcase_add_test(linear, test_linear_correlations);
    tcase_add_test(linear, test_linear_workspace);
    tcase_add_test(linear, test_linear_check_tolerances);
    tcase_add_test(linear, test_workspace_refused);
    tcase_add_test(linear, test_workspace_refused_cli);
    tcase_add_test(linear, test_correlated_group);
    tcase_add_test(linear, test_correlation_groups_agree);
    suite_add_tcase(s, linear);

    TCase *cli = tcase_create("cli");
    tcase_set_timeout(cli, 60);
    tcase_add_checked_fixture(cli, setup, teardown);
    tcase_add_test(cli, test_stdout_full);
    tcase_add_test(cli, test_output_mode_kept);
    tcase_add_test(cli, test_threads);
    tcase_add_test(cli, test_temp_removed_at_exit);
    tcase_add_test(cli, test_temp_removed_on_crash);
    tcase_add_test(cli, test_no_silent_clamps);
    tcase_add_test(cli, test_critical_stopped);
    tcase_add_test(cli, test_quadrature_words);
    tcase_add_test(cli, test_overflow_words);
    tcase_add_test(cli, test_tolerance_overflow_words);
    tcase_add_test(cli, test_out_of_memory);
    tcase_add_test(cli, test_correlation_needs_tolerance);
    tcase_add_test(cli, test_check_lists_correlations);
    tcase_add_test(cli, test_check_deep_chain);
    suite_add_tcase(s, cli);
    return s;
}
