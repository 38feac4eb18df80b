/* Model files: YAML (libyaml's document API) -> an spt_model, built through the public
 * API only.  The format is docs/model-format.md.  Every error goes to the caller's
 * spt_error with the file, and the line and column of the offending key or value; the
 * core's validation errors cite the joint or mass element they are about, through
 * spt_joint.line/col and spt_set_location(). */
#include <ctype.h>
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

#include "spintol.h"
#include "spintol_io.h"
#include "src/base/error.h"

#define MSG_LEN 640

typedef struct {
    yaml_document_t doc;
    spt_model *m;
    spt_error *err;    /* the caller's record (its source is the file) */
    int status;        /* first error, 0 while none */
    /* bodies as listed (first pass), for parents listed later and cycles */
    int nlisted;
    const char **listed_name;   /* nlisted, NULL where missing */
    const char **listed_parent; /* nlisted, NULL where missing */
    yaml_node_t **listed_node;  /* nlisted: the name's node (or the body's) */
    int *listed_slot;           /* a hash of listed_name: 2^k >= 2 nlisted slots, each
                                   a position + 1 or 0 (empty) */
    size_t nslot;
    yaml_node_t **tol_key;      /* nparam: the key of each parameter's tolerance, or NULL */
    yaml_mark_t fallback;       /* location of errors that have none: the bodies key */
} loader;

static const char *const top_keys[] = {"name",   "description", "gravity",    "parameters",
                                       "bodies", "tolerances",  "correlation", "loops"};
static const char *const body_keys[] = {"name", "joint", "point", "rod", "inertia", "mass"};
static const char *const joint_keys[] = {"name", "type", "parent", "at", "rotation",
                                         "axis", "speed", "stiffness", "rest", "damping",
                                         "force", "initial"};
static const char *const rotation_keys[] = {"axis", "angle"};
static const char *const point_keys[] = {"mass", "at"};
static const char *const rod_keys[] = {"mass", "length", "direction", "at"};
static const char *const inertia_keys[] = {"mass", "com", "I"};
static const char *const element_keys[] = {"point", "rod", "inertia"};
static const char *const tol_keys[] = {"tol", "dist"};
static const char *const loop_keys[] = {"name", "type", "body", "at",
                                        "to",   "to_at", "axis", "to_axis"};
#define NKEYS(a) ((int)(sizeof a / sizeof a[0]))

/* ---------------------------------------------------------------- errors ---- */

static int vfail(loader *ld, int status, int line, int col, const char *fmt, va_list ap)
{
    if (ld->status) /* the first error is the one reported */
        return ld->status;
    spti_error_vset(ld->err, status, line, col, fmt, ap);
    ld->status = status;
    return status;
}

#if defined(__GNUC__)
#define PRINTF_LIKE(f, a) __attribute__((format(printf, f, a)))
#else
#define PRINTF_LIKE(f, a)
#endif

/* Fail at a mark (0-based in libyaml, 1-based in messages). */
PRINTF_LIKE(4, 5)
static int fail_mark(loader *ld, int status, yaml_mark_t mark, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vfail(ld, status, (int)mark.line + 1, (int)mark.column + 1, fmt, ap);
    va_end(ap);
    return rc;
}

PRINTF_LIKE(4, 5)
static int fail(loader *ld, int status, const yaml_node_t *node, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int rc = vfail(ld, status, (int)node->start_mark.line + 1,
                   (int)node->start_mark.column + 1, fmt, ap);
    va_end(ap);
    return rc;
}

/* A builder call failed: report the core's message (and location if it has one). */
static int fail_core(loader *ld, int status, const yaml_node_t *node)
{
    const spt_error *e = spt_model_last_error(ld->m);
    int line = e->line, col = e->column;
    const char *msg = e->text[0] ? e->text : spt_strerror(status);
    if (line > 0) {
        yaml_mark_t mk = {0, (size_t)line - 1, (size_t)(col > 0 ? col - 1 : 0)};
        return fail_mark(ld, status, mk, "%s", msg);
    }
    if (node)
        return fail(ld, status, node, "%s", msg);
    return fail_mark(ld, status, ld->fallback, "%s", msg);
}

/* ----------------------------------------------------------------- nodes ---- */

static yaml_node_t *node_at(loader *ld, int index)
{
    return yaml_document_get_node(&ld->doc, index);
}

static const char *kind_name(const yaml_node_t *n)
{
    switch (n->type) {
    case YAML_SEQUENCE_NODE:
        return "a list";
    case YAML_MAPPING_NODE:
        return "a mapping";
    default:
        return "a value";
    }
}

/* The text of a scalar node; NULL (after failing) if it is not one or holds a NUL. */
static const char *scalar(loader *ld, yaml_node_t *n, const char *what)
{
    if (n->type != YAML_SCALAR_NODE) {
        fail(ld, SPT_EMODEL, n, "%s: expected a single value, found %s", what, kind_name(n));
        return NULL;
    }
    const char *s = (const char *)n->data.scalar.value;
    if (strlen(s) != n->data.scalar.length) {
        fail(ld, SPT_EMODEL, n, "%s: the value holds a NUL character", what);
        return NULL;
    }
    return s;
}

/* A plain scalar that YAML reads as null: `key:` with nothing, `~`, `null`. */
static int is_null(const yaml_node_t *n)
{
    if (n->type != YAML_SCALAR_NODE || n->data.scalar.style != YAML_PLAIN_SCALAR_STYLE)
        return 0;
    const char *s = (const char *)n->data.scalar.value;
    return !*s || !strcmp(s, "~") || !strcmp(s, "null") || !strcmp(s, "Null") ||
           !strcmp(s, "NULL");
}

/* Read a mapping with a fixed set of keys: values[i] is the value of keys[i] or NULL,
 * keynodes[i] (if not NULL) its key node.  Unknown and repeated keys are errors. */
static int read_map(loader *ld, yaml_node_t *node, const char *what, const char *const *keys,
                    int nkeys, yaml_node_t **values, yaml_node_t **keynodes)
{
    for (int i = 0; i < nkeys; i++) {
        values[i] = NULL;
        if (keynodes)
            keynodes[i] = NULL;
    }
    if (node->type != YAML_MAPPING_NODE)
        return fail(ld, SPT_EMODEL, node, "%s: expected a mapping of keys, found %s", what,
                    kind_name(node));
    for (yaml_node_pair_t *p = node->data.mapping.pairs.start;
         p < node->data.mapping.pairs.top; p++) {
        yaml_node_t *k = node_at(ld, p->key), *v = node_at(ld, p->value);
        if (!k || !v)
            return fail(ld, SPT_EMODEL, node, "%s: malformed mapping", what);
        const char *key = scalar(ld, k, what);
        if (!key)
            return ld->status;
        int found = -1;
        for (int i = 0; i < nkeys; i++)
            if (strcmp(keys[i], key) == 0)
                found = i;
        if (found < 0) {
            char allowed[256] = "";
            for (int i = 0; i < nkeys; i++) {
                size_t used = strlen(allowed);
                snprintf(allowed + used, sizeof allowed - used, "%s%s", i ? ", " : "", keys[i]);
            }
            return fail(ld, SPT_EMODEL, k, "unknown key '%.64s' in %s (allowed: %s)", key, what,
                        allowed);
        }
        if (values[found])
            return fail(ld, SPT_EMODEL, k, "duplicate key '%s' in %s (first at line %d)", key,
                        what, (int)values[found]->start_mark.line + 1);
        values[found] = v;
        if (keynodes)
            keynodes[found] = k;
    }
    return 0;
}

/* ------------------------------------------------------------ expressions ---- */

/* Column of byte `errcol` (1-based) of a scalar's text: quoted scalars start one later.
 * Exact for values on one line, which expressions are. */
static yaml_mark_t text_mark(const yaml_node_t *n, int errcol)
{
    yaml_mark_t mk = n->start_mark;
    int quoted = n->data.scalar.style == YAML_SINGLE_QUOTED_SCALAR_STYLE ||
                 n->data.scalar.style == YAML_DOUBLE_QUOTED_SCALAR_STYLE;
    if (errcol > 0 && n->start_mark.line == n->end_mark.line)
        mk.column += (size_t)(errcol - 1 + quoted);
    return mk;
}

/* A numeric field: an expression of the parameters and Omega, checked for finiteness at
 * the nominal parameters and Omega = 0 so that a division by zero cites this field. */
static int read_expr(loader *ld, yaml_node_t *n, const char *what, spt_expr *out)
{
    if (n->type == YAML_SCALAR_NODE && is_null(n))
        return fail(ld, SPT_EMODEL, n, "%s: missing value (expected a number or an expression)",
                    what);
    if (n->type != YAML_SCALAR_NODE)
        return fail(ld, SPT_EMODEL, n, "%s: expected a number or an expression, found %s",
                    what, kind_name(n));
    const char *text = scalar(ld, n, what);
    if (!text)
        return ld->status;
    int errcol = 0;
    spt_expr e = spt_parse(ld->m, text, &errcol);
    if (e < 0)
        return fail_mark(ld, -e, text_mark(n, errcol), "%s: %s", what, spt_model_error(ld->m));
    double v;
    spt_error ve;
    int rc = spt_expr_value(ld->m, e, 0.0, &v, &ve);
    if (rc == SPT_EDOMAIN)
        return fail(ld, rc, n,
                    "%s: '%.80s' is not finite at the nominal parameters and Omega = 0 "
                    "(division by zero or a function outside its domain)",
                    what, text);
    if (rc)
        return fail(ld, rc, n, "%s: %s", what, ve.text);
    *out = e;
    return 0;
}

/* A list of exactly n numeric fields (or n or n2 of them; n2 = 0 for none). */
static int read_vec(loader *ld, yaml_node_t *n, const char *what, int len, int len2,
                    spt_expr *out, int *count)
{
    int items = n->type == YAML_SEQUENCE_NODE
                    ? (int)(n->data.sequence.items.top - n->data.sequence.items.start)
                    : -1;
    if (items != len && (len2 == 0 || items != len2)) {
        char found[32];
        snprintf(found, sizeof found, "%d", items);
        const char *what_found = items < 0 ? kind_name(n) : found;
        if (len2)
            return fail(ld, SPT_EMODEL, n, "%s: expected a list of %d or %d numbers, found %s%s",
                        what, len, len2, what_found, items < 0 ? "" : " of them");
        return fail(ld, SPT_EMODEL, n, "%s: expected a list of %d numbers, found %s%s", what,
                    len, what_found, items < 0 ? "" : " of them");
    }
    for (int k = 0; k < items; k++) {
        yaml_node_t *item = node_at(ld, n->data.sequence.items.start[k]);
        if (!item)
            return fail(ld, SPT_EMODEL, n, "%s: malformed list", what);
        int rc = read_expr(ld, item, what, &out[k]);
        if (rc)
            return rc;
    }
    if (count)
        *count = items;
    return 0;
}

/* A constant (parameter values, tolerances): no names but pi and functions.  percent:
 * if not NULL, a trailing % is allowed and *percent says whether it was there. */
static int read_const(loader *ld, yaml_node_t *n, const char *what, double *value,
                      int *percent)
{
    if (n->type == YAML_SCALAR_NODE && is_null(n))
        return fail(ld, SPT_EMODEL, n, "%s: missing value (expected a number)", what);
    if (n->type != YAML_SCALAR_NODE)
        return fail(ld, SPT_EMODEL, n, "%s: expected a number, found %s", what, kind_name(n));
    const char *text = scalar(ld, n, what);
    if (!text)
        return ld->status;
    size_t len = strlen(text);
    char *copy = malloc(len + 1);
    if (!copy)
        return fail(ld, SPT_ENOMEM, n, "out of memory");
    memcpy(copy, text, len + 1);
    if (percent) {
        while (len && isspace((unsigned char)copy[len - 1]))
            copy[--len] = '\0';
        *percent = len && copy[len - 1] == '%';
        if (*percent)
            copy[--len] = '\0';
    }
    char msg[MSG_LEN];
    int errcol = 0;
    int rc = spt_io_constant(copy, value, &errcol, msg, sizeof msg);
    free(copy);
    if (rc)
        return fail_mark(ld, rc, text_mark(n, errcol), "%s: %s", what, msg);
    if (percent && *percent)
        *value /= 100;
    return 0;
}

/* ----------------------------------------------------------------- model ---- */

static int read_parameters(loader *ld, yaml_node_t *n)
{
    if (is_null(n))
        return 0;
    if (n->type != YAML_MAPPING_NODE)
        return fail(ld, SPT_EMODEL, n, "parameters: expected a mapping of names to values, "
                    "found %s", kind_name(n));
    for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top;
         p++) {
        yaml_node_t *k = node_at(ld, p->key), *v = node_at(ld, p->value);
        if (!k || !v)
            return fail(ld, SPT_EMODEL, n, "parameters: malformed mapping");
        const char *name = scalar(ld, k, "parameters");
        if (!name)
            return ld->status;
        if (!spt_io_valid_name(name))
            return fail(ld, SPT_ENAME, k,
                        "parameter name '%.64s' is not allowed (letters, digits and _, not "
                        "starting with a digit; not Omega, pi or a function name)",
                        name);
        /* the model knows its names; the first one's line is looked for only then */
        for (yaml_node_pair_t *q = n->data.mapping.pairs.start;
             spt_param_index(ld->m, name) >= 0 && q < p; q++) {
            yaml_node_t *qk = node_at(ld, q->key);
            if (qk && qk->type == YAML_SCALAR_NODE &&
                strcmp((const char *)qk->data.scalar.value, name) == 0)
                return fail(ld, SPT_ENAME, k, "duplicate parameter '%s' (first at line %d)",
                            name, (int)qk->start_mark.line + 1);
        }
        double value;
        int rc = read_const(ld, v, name, &value, NULL);
        if (rc)
            return rc;
        spt_expr e = spt_param(ld->m, name, value);
        if (e < 0)
            return fail_core(ld, -e, k);
    }
    return 0;
}

static int read_gravity(loader *ld, yaml_node_t *n)
{
    spt_expr g[3];
    int rc = read_vec(ld, n, "gravity", 3, 0, g, NULL);
    if (rc)
        return rc;
    rc = spt_set_gravity(ld->m, g);
    return rc ? fail_core(ld, rc, n) : 0;
}

/* FNV-1a: the slot of a body name in listed_slot. */
static size_t name_hash(const char *s)
{
    unsigned h = 2166136261u;
    for (; *s; s++)
        h = (h ^ (unsigned char)*s) * 16777619u;
    return h;
}

/* The position of a body listed (so far) under this name, or -1. */
static int listed_index(const loader *ld, const char *name)
{
    if (!ld->nslot)
        return -1;
    for (size_t at = name_hash(name) & (ld->nslot - 1);; at = (at + 1) & (ld->nslot - 1)) {
        int i = ld->listed_slot[at] - 1;
        if (i < 0)
            return -1;
        if (strcmp(ld->listed_name[i], name) == 0)
            return i;
    }
}

static void listed_add(loader *ld, int i)
{
    size_t at = name_hash(ld->listed_name[i]) & (ld->nslot - 1);
    while (ld->listed_slot[at])
        at = (at + 1) & (ld->nslot - 1);
    ld->listed_slot[at] = i + 1;
}

/* First pass over bodies: names (unique, not "ground") and parents as written. */
static int list_bodies(loader *ld, yaml_node_t *n)
{
    if (n->type != YAML_SEQUENCE_NODE)
        return fail(ld, SPT_EMODEL, n, "bodies: expected a list of bodies (- name: ...), "
                    "found %s", kind_name(n));
    int count = (int)(n->data.sequence.items.top - n->data.sequence.items.start);
    if (count == 0)
        return fail(ld, SPT_EMODEL, n, "bodies: the list is empty");
    ld->listed_name = calloc((size_t)count, sizeof *ld->listed_name);
    ld->listed_parent = calloc((size_t)count, sizeof *ld->listed_parent);
    ld->listed_node = calloc((size_t)count, sizeof *ld->listed_node);
    for (ld->nslot = 16; ld->nslot < 2 * (size_t)count; ld->nslot *= 2)
        ;
    ld->listed_slot = calloc(ld->nslot, sizeof *ld->listed_slot);
    if (!ld->listed_name || !ld->listed_parent || !ld->listed_node || !ld->listed_slot)
        return fail(ld, SPT_ENOMEM, n, "out of memory");
    ld->nlisted = count;
    for (int i = 0; i < count; i++) {
        yaml_node_t *b = node_at(ld, n->data.sequence.items.start[i]);
        if (!b)
            return fail(ld, SPT_EMODEL, n, "bodies: malformed list");
        yaml_node_t *v[NKEYS(body_keys)];
        int rc = read_map(ld, b, "body", body_keys, NKEYS(body_keys), v, NULL);
        if (rc)
            return rc;
        if (!v[0])
            return fail(ld, SPT_EMODEL, b, "body: missing 'name'");
        const char *name = scalar(ld, v[0], "name");
        if (!name)
            return ld->status;
        if (!*name)
            return fail(ld, SPT_ENAME, v[0], "name: a body needs a name");
        if (strcmp(name, "ground") == 0)
            return fail(ld, SPT_ENAME, v[0], "'ground' is the fixed frame, not a body name");
        int j = listed_index(ld, name);
        if (j >= 0)
            return fail(ld, SPT_ENAME, v[0], "duplicate body name '%s' (first at line %d)",
                        name, (int)ld->listed_node[j]->start_mark.line + 1);
        ld->listed_name[i] = name;
        ld->listed_node[i] = v[0];
        listed_add(ld, i);
        if (v[1] && v[1]->type == YAML_MAPPING_NODE) {
            for (yaml_node_pair_t *p = v[1]->data.mapping.pairs.start;
                 p < v[1]->data.mapping.pairs.top; p++) {
                yaml_node_t *k = node_at(ld, p->key), *pv = node_at(ld, p->value);
                if (k && pv && k->type == YAML_SCALAR_NODE && pv->type == YAML_SCALAR_NODE &&
                    strcmp((const char *)k->data.scalar.value, "parent") == 0)
                    ld->listed_parent[i] = (const char *)pv->data.scalar.value;
            }
        }
    }
    return 0;
}

/* The body index of body i's parent: ground, or a body listed (and added) before it. */
static int resolve_parent(loader *ld, int i, yaml_node_t *pnode, int *parent)
{
    if (pnode->type == YAML_SEQUENCE_NODE)
        return fail(ld, SPT_EMODEL, pnode, "parent: a list of parents would close a "
                    "kinematic loop, which tree joints cannot: each body hangs from exactly "
                    "one parent through its joint");
    const char *name = scalar(ld, pnode, "parent");
    if (!name)
        return ld->status;
    if (strcmp(name, "ground") == 0) {
        *parent = SPT_GROUND;
        return 0;
    }
    int k = listed_index(ld, name);
    if (k < 0)
        return fail(ld, SPT_ENAME, pnode, "parent: unknown body '%.64s' (a body listed "
                    "before this one, or ground)", name);
    if (k < i) {
        *parent = k + 1; /* bodies are numbered from 1 in the order they are listed */
        return 0;
    }
    if (k == i)
        return fail(ld, SPT_EMODEL, pnode, "parent: body '%s' cannot be its own parent "
                    "(a cycle)", name);
    /* Listed later: follow the parents; coming back to body i is a cycle. */
    char chain[256];
    snprintf(chain, sizeof chain, "%s -> %s", ld->listed_name[i], name);
    for (int step = 0, at = k; step < ld->nlisted && at >= 0; step++) {
        const char *next = ld->listed_parent[at];
        if (!next)
            break;
        size_t used = strlen(chain);
        snprintf(chain + used, sizeof chain - used, " -> %s", next);
        at = listed_index(ld, next);
        if (at == i)
            return fail(ld, SPT_EMODEL, pnode, "parent: the bodies form a cycle (%s)", chain);
    }
    return fail(ld, SPT_EMODEL, pnode,
                "parent: body '%s' is listed after '%s': list every parent before its "
                "children",
                name, ld->listed_name[i]);
}

static int read_joint(loader *ld, int i, const char *body, yaml_node_t *n, spt_joint *j)
{
    enum { J_NAME, J_TYPE, J_PARENT, J_AT, J_ROT, J_AXIS, J_SPEED, J_STIFF, J_REST,
           J_DAMP, J_FORCE, J_INIT };
    yaml_node_t *v[NKEYS(joint_keys)], *k[NKEYS(joint_keys)];
    int rc = read_map(ld, n, "joint", joint_keys, NKEYS(joint_keys), v, k);
    if (rc)
        return rc;
    spt_joint_init(j);
    j->line = (int)n->start_mark.line + 1;
    j->col = (int)n->start_mark.column + 1;
    j->name = body;
    if (v[J_NAME]) {
        j->name = scalar(ld, v[J_NAME], "name");
        if (!j->name)
            return ld->status;
        if (!*j->name)
            return fail(ld, SPT_ENAME, v[J_NAME], "name: a joint's name cannot be empty");
    }
    if (v[J_TYPE]) {
        const char *t = scalar(ld, v[J_TYPE], "type");
        if (!t)
            return ld->status;
        if (!strcmp(t, "revolute"))
            j->type = SPT_REVOLUTE;
        else if (!strcmp(t, "prismatic"))
            j->type = SPT_PRISMATIC;
        else if (!strcmp(t, "fixed"))
            j->type = SPT_FIXED;
        else
            return fail(ld, SPT_EMODEL, v[J_TYPE], "type: unknown joint type '%.64s' "
                        "(revolute, prismatic or fixed)", t);
    }
    if (!v[J_PARENT])
        return fail(ld, SPT_EMODEL, n, "joint: missing 'parent' (a body listed before, or "
                    "ground)");
    rc = resolve_parent(ld, i, v[J_PARENT], &j->parent);
    if (!rc && v[J_AT])
        rc = read_vec(ld, v[J_AT], "at", 3, 0, j->at, NULL);
    if (!rc && v[J_ROT]) {
        yaml_node_t *r[NKEYS(rotation_keys)];
        rc = read_map(ld, v[J_ROT], "rotation", rotation_keys, NKEYS(rotation_keys), r, NULL);
        if (!rc && (!r[0] || !r[1]))
            rc = fail(ld, SPT_EMODEL, v[J_ROT], "rotation: needs 'axis' and 'angle' (rad)");
        if (!rc)
            rc = read_vec(ld, r[0], "rotation axis", 3, 0, j->rotation_axis, NULL);
        if (!rc)
            rc = read_expr(ld, r[1], "rotation angle", &j->rotation_angle);
    }
    if (rc)
        return rc;
    /* Keys that mean nothing for a weld are errors, not silently ignored. */
    if (j->type == SPT_FIXED)
        for (int key = J_AXIS; key <= J_INIT; key++)
            if (v[key])
                return fail(ld, SPT_EMODEL, k[key], "a fixed joint has no '%s'",
                            joint_keys[key]);
    if (v[J_AXIS])
        rc = read_vec(ld, v[J_AXIS], "axis", 3, 0, j->axis, NULL);
    const struct {
        int key;
        spt_expr *out;
    } scalars[] = {{J_SPEED, &j->speed},  {J_STIFF, &j->stiffness}, {J_REST, &j->rest},
                   {J_DAMP, &j->damping}, {J_FORCE, &j->force},     {J_INIT, &j->initial}};
    for (int s = 0; !rc && s < NKEYS(scalars); s++)
        if (v[scalars[s].key])
            rc = read_expr(ld, v[scalars[s].key], joint_keys[scalars[s].key], scalars[s].out);
    j->prescribed = v[J_SPEED] != NULL;
    return rc;
}

/* One mass element of a body: kind 0 point, 1 rod, 2 inertia; n its mapping. */
static int read_element(loader *ld, int body, int kind, yaml_node_t *n)
{
    static const spt_expr zero3[3] = {SPT_ZERO, SPT_ZERO, SPT_ZERO};
    spt_expr mass, length, vec[3], at[3], I[6];
    yaml_node_t *v[4];
    int rc;
    memcpy(at, zero3, sizeof at);
    memcpy(vec, zero3, sizeof vec);
    spt_set_location(ld->m, (int)n->start_mark.line + 1, (int)n->start_mark.column + 1);
    if (kind == 0) {
        rc = read_map(ld, n, "point", point_keys, NKEYS(point_keys), v, NULL);
        if (!rc && !v[0])
            rc = fail(ld, SPT_EMODEL, n, "point: missing 'mass'");
        if (!rc)
            rc = read_expr(ld, v[0], "mass", &mass);
        if (!rc && v[1])
            rc = read_vec(ld, v[1], "at", 3, 0, at, NULL);
        if (!rc && (rc = spt_add_point(ld->m, body, mass, at)))
            rc = fail_core(ld, rc, n);
        return rc;
    }
    if (kind == 1) {
        rc = read_map(ld, n, "rod", rod_keys, NKEYS(rod_keys), v, NULL);
        for (int key = 0; !rc && key < 3; key++)
            if (!v[key])
                rc = fail(ld, SPT_EMODEL, n, "rod: missing '%s'", rod_keys[key]);
        if (!rc)
            rc = read_expr(ld, v[0], "mass", &mass);
        if (!rc)
            rc = read_expr(ld, v[1], "length", &length);
        if (!rc)
            rc = read_vec(ld, v[2], "direction", 3, 0, vec, NULL);
        if (!rc && v[3])
            rc = read_vec(ld, v[3], "at", 3, 0, at, NULL);
        if (!rc && (rc = spt_add_rod(ld->m, body, mass, length, vec, at)))
            rc = fail_core(ld, rc, n);
        return rc;
    }
    rc = read_map(ld, n, "inertia", inertia_keys, NKEYS(inertia_keys), v, NULL);
    if (!rc && !v[0])
        rc = fail(ld, SPT_EMODEL, n, "inertia: missing 'mass'");
    if (!rc && !v[2])
        rc = fail(ld, SPT_EMODEL, n, "inertia: missing 'I' ([Ixx, Iyy, Izz, Ixy, Ixz, Iyz] "
                  "about the centre of mass)");
    if (!rc)
        rc = read_expr(ld, v[0], "mass", &mass);
    if (!rc && v[1])
        rc = read_vec(ld, v[1], "com", 3, 0, vec, NULL);
    int nI = 0;
    if (!rc)
        rc = read_vec(ld, v[2], "I", 6, 3, I, &nI);
    for (int k = nI; k < 6; k++)
        I[k] = SPT_ZERO; /* three values: principal axes along the body frame */
    if (!rc && (rc = spt_add_inertia(ld->m, body, mass, vec, I)))
        rc = fail_core(ld, rc, n);
    return rc;
}

static int read_body(loader *ld, int i, yaml_node_t *n)
{
    enum { B_NAME, B_JOINT, B_POINT, B_ROD, B_INERTIA, B_MASS };
    yaml_node_t *v[NKEYS(body_keys)];
    int rc = read_map(ld, n, "body", body_keys, NKEYS(body_keys), v, NULL);
    if (rc)
        return rc;
    const char *name = ld->listed_name[i];
    if (!v[B_JOINT])
        return fail(ld, SPT_EMODEL, n, "body '%s': missing 'joint' (its joint to the parent)",
                    name);
    spt_joint j;
    rc = read_joint(ld, i, name, v[B_JOINT], &j);
    if (rc)
        return rc;
    int body = spt_body_add(ld->m, name, &j);
    if (body < 0)
        return fail_core(ld, -body, v[B_JOINT]);
    for (int kind = 0; kind < 3; kind++)
        if (v[B_POINT + kind] && (rc = read_element(ld, body, kind, v[B_POINT + kind])))
            return rc;
    yaml_node_t *list = v[B_MASS];
    if (!list)
        return 0;
    if (list->type != YAML_SEQUENCE_NODE)
        return fail(ld, SPT_EMODEL, list, "mass: expected a list of elements "
                    "(- rod: {...}, - point: {...}, - inertia: {...}), found %s",
                    kind_name(list));
    for (yaml_node_item_t *it = list->data.sequence.items.start;
         it < list->data.sequence.items.top; it++) {
        yaml_node_t *item = node_at(ld, *it), *e[NKEYS(element_keys)];
        if (!item)
            return fail(ld, SPT_EMODEL, list, "mass: malformed list");
        rc = read_map(ld, item, "mass list item", element_keys, NKEYS(element_keys), e, NULL);
        if (rc)
            return rc;
        int kinds = 0;
        for (int kind = 0; kind < 3; kind++)
            kinds += e[kind] != NULL;
        if (kinds != 1)
            return fail(ld, SPT_EMODEL, item, "mass: each item is one element, such as "
                        "{rod: {...}}");
        for (int kind = 0; kind < 3; kind++)
            if (e[kind] && (rc = read_element(ld, body, kind, e[kind])))
                return rc;
    }
    return 0;
}

/* tol_key, all NULL: no parameter has a tolerance yet. */
static int tolerance_keys(loader *ld, yaml_node_t *n)
{
    if (!ld->tol_key)
        ld->tol_key = calloc((size_t)spt_nparam(ld->m), sizeof *ld->tol_key);
    return ld->tol_key ? 0 : fail(ld, SPT_ENOMEM, n, "out of memory");
}

static int read_tolerances(loader *ld, yaml_node_t *n)
{
    if (is_null(n))
        return 0;
    if (n->type != YAML_MAPPING_NODE)
        return fail(ld, SPT_EMODEL, n, "tolerances: expected a mapping of parameter names to "
                    "tolerances, found %s", kind_name(n));
    if (tolerance_keys(ld, n))
        return ld->status;
    for (yaml_node_pair_t *p = n->data.mapping.pairs.start; p < n->data.mapping.pairs.top;
         p++) {
        yaml_node_t *k = node_at(ld, p->key), *v = node_at(ld, p->value);
        if (!k || !v)
            return fail(ld, SPT_EMODEL, n, "tolerances: malformed mapping");
        const char *name = scalar(ld, k, "tolerances");
        if (!name)
            return ld->status;
        spt_tolerance t = {.dist = SPT_DIST_NORMAL};
        t.param = spt_param_index(ld->m, name);
        if (t.param <= 0)
            return fail(ld, SPT_ENAME, k, "tolerance on unknown parameter '%.64s'%s", name,
                        t.param == 0 ? " (the speed is set with --omega)" : "");
        if (ld->tol_key[t.param])
            return fail(ld, SPT_ENAME, k, "duplicate tolerance on '%s' (first at line %d)",
                        name, (int)ld->tol_key[t.param]->start_mark.line + 1);
        ld->tol_key[t.param] = k;
        yaml_node_t *tv = v;
        if (v->type == YAML_MAPPING_NODE) {
            yaml_node_t *f[NKEYS(tol_keys)];
            int rc = read_map(ld, v, "tolerance", tol_keys, NKEYS(tol_keys), f, NULL);
            if (rc)
                return rc;
            if (!f[0])
                return fail(ld, SPT_EMODEL, v, "tolerance: missing 'tol'");
            tv = f[0];
            if (f[1]) {
                const char *d = scalar(ld, f[1], "dist");
                if (!d)
                    return ld->status;
                if (!strcmp(d, "uniform"))
                    t.dist = SPT_DIST_UNIFORM;
                else if (strcmp(d, "normal") != 0)
                    return fail(ld, SPT_EMODEL, f[1], "dist: unknown distribution '%.64s' "
                                "(normal or uniform)", d);
            }
        }
        int rc = read_const(ld, tv, "tolerance", &t.tol, &t.relative);
        if (rc)
            return rc;
        if (t.tol < 0)
            return fail(ld, SPT_EMODEL, tv, "tolerance on '%s' is negative: write the "
                        "half-width T of the band +-T (T >= 0)", name);
        spt_set_location(ld->m, (int)tv->start_mark.line + 1, (int)tv->start_mark.column + 1);
        rc = spt_add_tolerance(ld->m, &t);
        if (rc)
            return fail_core(ld, rc, tv);
    }
    return 0;
}

/* correlation: a list of [P, Q, rho], coefficients between two tolerances. */
static int read_correlations(loader *ld, yaml_node_t *n)
{
    if (is_null(n))
        return 0;
    if (n->type != YAML_SEQUENCE_NODE)
        return fail(ld, SPT_EMODEL, n, "correlation: expected a list of [P, Q, rho], found %s",
                    kind_name(n));
    for (yaml_node_item_t *it = n->data.sequence.items.start; it < n->data.sequence.items.top;
         it++) {
        yaml_node_t *item = node_at(ld, *it);
        if (!item)
            return fail(ld, SPT_EMODEL, n, "correlation: malformed list");
        if (item->type != YAML_SEQUENCE_NODE ||
            item->data.sequence.items.top - item->data.sequence.items.start != 3)
            return fail(ld, SPT_EMODEL, item, "correlation: each item is [P, Q, rho], e.g. "
                        "[L1, L2, 0.5]");
        int param[2];
        for (int k = 0; k < 2; k++) {
            yaml_node_t *pn = node_at(ld, item->data.sequence.items.start[k]);
            const char *name = pn ? scalar(ld, pn, "correlation") : NULL;
            if (!name)
                return ld->status ? ld->status : fail(ld, SPT_EMODEL, item, "correlation: "
                                                      "malformed item");
            param[k] = spt_param_index(ld->m, name);
            if (param[k] <= 0)
                return fail(ld, SPT_ENAME, pn, "correlation of unknown parameter '%.64s'",
                            name);
            /* a correlation is between two tolerances: one on nothing would be ignored */
            if (tolerance_keys(ld, pn))
                return ld->status;
            if (!ld->tol_key[param[k]])
                return fail(ld, SPT_EMODEL, pn, "correlation of '%s', which has no "
                            "tolerance (add one under tolerances:)", name);
        }
        yaml_node_t *rn = node_at(ld, item->data.sequence.items.start[2]);
        double rho;
        int rc = rn ? read_const(ld, rn, "correlation", &rho, NULL)
                    : fail(ld, SPT_EMODEL, item, "correlation: malformed item");
        if (rc)
            return rc;
        spt_set_location(ld->m, (int)item->start_mark.line + 1,
                         (int)item->start_mark.column + 1);
        rc = spt_add_correlation(ld->m, param[0], param[1], rho);
        if (rc)
            return fail_core(ld, rc, item);
    }
    return 0;
}

/* ----------------------------------------------------------------- loops ---- */

/* A loop's end: a body by name (the ground only where allow_ground). */
static int loop_body(loader *ld, yaml_node_t *n, const char *what, int allow_ground, int *body)
{
    const char *name = scalar(ld, n, what);
    if (!name)
        return ld->status;
    if (strcmp(name, "ground") == 0) {
        if (!allow_ground)
            return fail(ld, SPT_EMODEL, n, "%s: a loop's 'body' is a body; the ground can "
                        "only be its other end ('to')", what);
        *body = SPT_GROUND;
        return 0;
    }
    int k = listed_index(ld, name);
    if (k < 0)
        return fail(ld, SPT_ENAME, n, "%s: unknown body '%.64s' (a body of the model%s)", what,
                    name, allow_ground ? ", or ground" : "");
    *body = k + 1;
    return 0;
}

static int read_loop(loader *ld, yaml_node_t *n)
{
    enum { L_NAME, L_TYPE, L_BODY, L_AT, L_TO, L_TO_AT, L_AXIS, L_TO_AXIS };
    yaml_node_t *v[NKEYS(loop_keys)], *k[NKEYS(loop_keys)];
    int rc = read_map(ld, n, "loop", loop_keys, NKEYS(loop_keys), v, k);
    if (rc)
        return rc;
    spt_loop l;
    spt_loop_init(&l);
    l.line = (int)n->start_mark.line + 1;
    l.col = (int)n->start_mark.column + 1;
    static const char *const required[] = {"name", "type", "body", "to"};
    const int req_keys[] = {L_NAME, L_TYPE, L_BODY, L_TO};
    for (int i = 0; i < 4; i++)
        if (!v[req_keys[i]])
            return fail(ld, SPT_EMODEL, n, "loop: missing '%s'", required[i]);
    l.name = scalar(ld, v[L_NAME], "name");
    if (!l.name)
        return ld->status;
    if (!*l.name)
        return fail(ld, SPT_ENAME, v[L_NAME], "name: a loop needs a name");
    const char *t = scalar(ld, v[L_TYPE], "type");
    if (!t)
        return ld->status;
    if (!strcmp(t, "ball"))
        l.type = SPT_LOOP_BALL;
    else if (!strcmp(t, "hinge"))
        l.type = SPT_LOOP_HINGE;
    else
        return fail(ld, SPT_EMODEL, v[L_TYPE], "type: unknown loop type '%.64s' (ball: two "
                    "points coincide; hinge: and two axes stay parallel)", t);
    if ((rc = loop_body(ld, v[L_BODY], "body", 0, &l.body)) ||
        (rc = loop_body(ld, v[L_TO], "to", 1, &l.to)))
        return rc;
    if (l.to == l.body)
        return fail(ld, SPT_EMODEL, v[L_TO], "loop '%s' joins body '%s' to itself: a loop "
                    "closes a chain between two different bodies", l.name,
                    ld->listed_name[l.body - 1]);
    if (l.type == SPT_LOOP_BALL) {
        for (int key = L_AXIS; key <= L_TO_AXIS; key++)
            if (v[key])
                return fail(ld, SPT_EMODEL, k[key], "a ball loop has no '%s' (a hinge loop "
                            "keeps two axes parallel)", loop_keys[key]);
    } else if (!v[L_AXIS] || !v[L_TO_AXIS]) {
        return fail(ld, SPT_EMODEL, n, "hinge loop '%s': missing '%s' (the axis fixed in %s "
                    "that stays parallel to the other)", l.name,
                    v[L_AXIS] ? "to_axis" : "axis", v[L_AXIS] ? "'to'" : "'body'");
    }
    const struct {
        int key;
        spt_expr *out;
    } vecs[] = {{L_AT, l.at}, {L_TO_AT, l.to_at}, {L_AXIS, l.axis}, {L_TO_AXIS, l.to_axis}};
    for (int i = 0; !rc && i < NKEYS(vecs); i++)
        if (v[vecs[i].key])
            rc = read_vec(ld, v[vecs[i].key], loop_keys[vecs[i].key], 3, 0, vecs[i].out, NULL);
    if (rc)
        return rc;
    int index = spt_add_loop(ld->m, &l);
    return index < 0 ? fail_core(ld, -index, n) : 0;
}

static int read_loops(loader *ld, yaml_node_t *n)
{
    if (is_null(n))
        return 0;
    if (n->type != YAML_SEQUENCE_NODE)
        return fail(ld, SPT_EMODEL, n, "loops: expected a list of loops (- {name: ..., type: "
                    "ball, body: ..., at: [...], to: ..., to_at: [...]}), found %s",
                    kind_name(n));
    for (yaml_node_item_t *it = n->data.sequence.items.start; it < n->data.sequence.items.top;
         it++) {
        yaml_node_t *item = node_at(ld, *it);
        if (!item)
            return fail(ld, SPT_EMODEL, n, "loops: malformed list");
        int rc = read_loop(ld, item);
        if (rc)
            return rc;
    }
    return 0;
}

/* After finalize: the loops close from the joints' initial values at the nominal
 * parameters (the error cites the loop), and leave a degree of freedom (at the key). */
static int check_loops(loader *ld, yaml_node_t *key)
{
    if (spt_nloop(ld->m) == 0)
        return 0;
    spt_data *d = spt_data_create(ld->m);
    if (!d)
        return fail(ld, SPT_ENOMEM, key, "out of memory");
    int rc = spt_assemble(d);
    if (rc) {
        const spt_error *e = spt_data_last_error(d);
        if (e->line > 0) {
            yaml_mark_t mk = {0, (size_t)e->line - 1, (size_t)(e->column > 0 ? e->column - 1 : 0)};
            fail_mark(ld, rc, mk, "%s", e->text);
        } else {
            fail(ld, rc, key, "%s", e->text[0] ? e->text : spt_strerror(rc));
        }
    } else if (spt_ndof(d) == 0) {
        rc = fail(ld, SPT_EMODEL, key, "the loops remove every degree of freedom: %d free "
                  "joints and %d constraint equations of rank %d at the initial configuration "
                  "leave nothing to move", spt_nfree(ld->m), spt_nconstraint(ld->m),
                  spt_constraint_rank(d));
    }
    spt_data_free(d);
    return rc;
}

static int read_model(loader *ld, yaml_node_t *root)
{
    enum { T_NAME, T_DESC, T_GRAVITY, T_PARAMS, T_BODIES, T_TOLS, T_CORR, T_LOOPS };
    yaml_node_t *v[NKEYS(top_keys)], *k[NKEYS(top_keys)];
    if (root->type != YAML_MAPPING_NODE)
        return fail(ld, SPT_EMODEL, root, "a model file is a mapping of keys (name, "
                    "parameters, bodies, tolerances, ...), found %s", kind_name(root));
    int rc = read_map(ld, root, "the model", top_keys, NKEYS(top_keys), v, k);
    if (rc)
        return rc;
    ld->fallback = root->start_mark;
    for (int key = T_NAME; key <= T_DESC; key++)
        if (v[key] && !scalar(ld, v[key], top_keys[key]))
            return ld->status;
    /* Parameters first: every other field may use them, wherever it is in the file. */
    if (v[T_PARAMS] && (rc = read_parameters(ld, v[T_PARAMS])))
        return rc;
    if (v[T_GRAVITY] && (rc = read_gravity(ld, v[T_GRAVITY])))
        return rc;
    if (!v[T_BODIES])
        return fail(ld, SPT_EMODEL, root, "the model has no 'bodies'");
    ld->fallback = k[T_BODIES]->start_mark;
    if ((rc = list_bodies(ld, v[T_BODIES])))
        return rc;
    for (int i = 0; i < ld->nlisted; i++) {
        yaml_node_t *b = node_at(ld, v[T_BODIES]->data.sequence.items.start[i]);
        if ((rc = read_body(ld, i, b)))
            return rc;
    }
    if (v[T_TOLS] && (rc = read_tolerances(ld, v[T_TOLS])))
        return rc;
    if (v[T_CORR] && (rc = read_correlations(ld, v[T_CORR])))
        return rc;
    if (v[T_LOOPS] && (rc = read_loops(ld, v[T_LOOPS])))
        return rc;
    rc = spt_model_finalize(ld->m);
    if (rc)
        return fail_core(ld, rc, NULL);
    return v[T_LOOPS] ? check_loops(ld, k[T_LOOPS]) : 0;
}

/* ---------------------------------------------------------------- limits ---- */

/* Where byte `offset` of the text is (for the size limit's message). */
static yaml_mark_t byte_mark(const char *text, size_t offset)
{
    yaml_mark_t mk = {offset, 0, 0};
    for (size_t i = 0; i < offset; i++) {
        if (text[i] == '\n')
            mk.line++, mk.column = 0;
        else
            mk.column++;
    }
    return mk;
}

/* An anchor seen by the scan: its name and how many nodes an alias of it stands for. */
typedef struct {
    char *name;
    double size;
} scan_anchor;

/* Record an anchor (names: a copy); 0, or the status after failing. */
static int scan_anchor_add(loader *ld, scan_anchor *a, int *count, const yaml_char_t *name,
                           double size, yaml_mark_t mark)
{
    if (*count == SPT_MAX_ANCHORS)
        return fail_mark(ld, SPT_EMODEL, mark, "more than %d YAML anchors (&name): the limit "
                         "of a model file", SPT_MAX_ANCHORS);
    size_t len = strlen((const char *)name);
    a[*count].name = malloc(len + 1);
    if (!a[*count].name)
        return fail_mark(ld, SPT_ENOMEM, mark, "out of memory");
    memcpy(a[*count].name, name, len + 1);
    a[*count].size = size;
    (*count)++;
    return 0;
}

/* Before libyaml builds the document, its events are counted against the limits it does
 * not keep itself: nesting (its scanner is quadratic in the depth of flow collections,
 * and a deep file is no model), anchors and aliases (it resolves each alias by a linear
 * search of the anchors), and the nodes the loader would visit with every alias
 * expanded (a small file can alias its way to billions).  A syntax error ends the scan
 * quietly: yaml_parser_load reports it, having read no further. */
static int scan_limits(loader *ld, const char *text, size_t len)
{
    yaml_parser_t p;
    if (!yaml_parser_initialize(&p))
        return fail_mark(ld, SPT_ENOMEM, (yaml_mark_t){0, 0, 0}, "out of memory");
    yaml_parser_set_input_string(&p, (const unsigned char *)text, len);
    scan_anchor *anchor = calloc(SPT_MAX_ANCHORS, sizeof *anchor);
    struct {
        double size;       /* nodes so far: this collection and what it holds */
        yaml_char_t *name; /* its anchor (owned by the event of its start), or NULL */
        yaml_event_t start;
    } open[SPT_MAX_DEPTH];
    int depth = 0, nanchor = 0, rc = anchor ? 0 : fail_mark(ld, SPT_ENOMEM, (yaml_mark_t){0, 0, 0},
                                                           "out of memory");
    long aliases = 0;
    double total = 0;
    for (int done = 0; !rc && !done;) {
        yaml_event_t ev;
        if (!yaml_parser_parse(&p, &ev))
            break;
        double size = -1; /* a node that ends here, and its size */
        const yaml_char_t *name = NULL;
        switch (ev.type) {
        case YAML_SEQUENCE_START_EVENT:
        case YAML_MAPPING_START_EVENT:
            if (depth == SPT_MAX_DEPTH) {
                rc = fail_mark(ld, SPT_EMODEL, ev.start_mark, "collections nested more than "
                               "%d deep: the limit of a model file", SPT_MAX_DEPTH);
                break;
            }
            open[depth].size = 1;
            open[depth].name = ev.type == YAML_SEQUENCE_START_EVENT
                                   ? ev.data.sequence_start.anchor
                                   : ev.data.mapping_start.anchor;
            open[depth++].start = ev; /* kept until its end: it owns the anchor name */
            continue;
        case YAML_SEQUENCE_END_EVENT:
        case YAML_MAPPING_END_EVENT:
            if (depth > 0) {
                depth--;
                size = open[depth].size;
                if (open[depth].name)
                    rc = scan_anchor_add(ld, anchor, &nanchor, open[depth].name, size,
                                         open[depth].start.start_mark);
                yaml_event_delete(&open[depth].start);
            }
            break;
        case YAML_SCALAR_EVENT:
            size = 1;
            name = ev.data.scalar.anchor;
            if (name)
                rc = scan_anchor_add(ld, anchor, &nanchor, name, size, ev.start_mark);
            break;
        case YAML_ALIAS_EVENT:
            if (++aliases > SPT_MAX_ALIASES) {
                rc = fail_mark(ld, SPT_EMODEL, ev.start_mark, "more than %d YAML aliases "
                               "(*name): the limit of a model file", SPT_MAX_ALIASES);
                break;
            }
            size = 1; /* an unknown anchor: libyaml says so */
            for (int a = nanchor - 1; a >= 0; a--) /* the latest definition */
                if (!strcmp(anchor[a].name, (const char *)ev.data.alias.anchor)) {
                    size = anchor[a].size;
                    break;
                }
            break;
        case YAML_STREAM_END_EVENT:
            done = 1;
            break;
        default:
            break;
        }
        if (!rc && size >= 0) {
            double *into = depth > 0 ? &open[depth - 1].size : &total;
            *into += size;
            if (*into > SPT_MAX_NODES)
                rc = fail_mark(ld, SPT_EMODEL, ev.start_mark, "with its aliases expanded, the "
                               "file holds more than %ld YAML nodes: the limit of a model "
                               "file", (long)SPT_MAX_NODES);
        }
        yaml_event_delete(&ev);
    }
    while (depth > 0)
        yaml_event_delete(&open[--depth].start);
    for (int a = 0; a < nanchor; a++)
        free(anchor[a].name);
    free(anchor);
    yaml_parser_delete(&p);
    return rc;
}

static const char *yaml_problem(const yaml_parser_t *p)
{
    switch (p->error) {
    case YAML_MEMORY_ERROR:
        return "out of memory";
    case YAML_READER_ERROR:
        return "cannot read the text (not UTF-8?)";
    default:
        return p->problem ? p->problem : "malformed YAML";
    }
}

/* A failure with no place in the text: the file cannot be read, or memory ran out. */
static spt_model *load_failed(spt_error *err, int status, const char *text)
{
    spti_error_set(err, status, 0, 0, "%s", text);
    return NULL;
}

spt_model *spt_load_model_text(const char *text, size_t len, const char *name,
                               spt_error *err)
{
    spt_error local;
    if (!err)
        err = &local;
    spti_error_clear(err);
    spti_error_source(err, name ? name : "<model>");
    loader ld = {.err = err};
    if (!text)
        return load_failed(err, SPT_EINVAL, "no text");
    if (len > (size_t)SPT_MAX_FILE_BYTES) {
        fail_mark(&ld, SPT_EMODEL, byte_mark(text, (size_t)SPT_MAX_FILE_BYTES),
                  "the model file is larger than %ld bytes (16 MiB), the limit of a model "
                  "file", (long)SPT_MAX_FILE_BYTES);
        return NULL;
    }
    if (scan_limits(&ld, text, len))
        return NULL;
    ld.m = spt_model_create();
    if (!ld.m)
        return load_failed(err, SPT_ENOMEM, "out of memory");

    yaml_parser_t parser;
    if (!yaml_parser_initialize(&parser)) {
        spt_model_free(ld.m);
        return load_failed(err, SPT_ENOMEM, "out of memory");
    }
    yaml_parser_set_input_string(&parser, (const unsigned char *)text, len);
    int have_doc = 0;
    if (!yaml_parser_load(&parser, &ld.doc)) {
        yaml_mark_t mk = parser.problem_mark;
        if (parser.error == YAML_MEMORY_ERROR) {
            fail_mark(&ld, SPT_ENOMEM, mk, "out of memory while reading the YAML");
        } else if (parser.error == YAML_READER_ERROR) {
            mk.line = 0; /* the reader knows only a byte offset */
            mk.column = 0;
            fail_mark(&ld, SPT_EMODEL, mk, "malformed YAML: %s at byte %zu", yaml_problem(&parser),
                      parser.problem_offset);
        } else if (parser.context) {
            fail_mark(&ld, SPT_EMODEL, mk, "malformed YAML: %s %s (line %d)",
                      yaml_problem(&parser), parser.context, (int)parser.context_mark.line + 1);
        } else {
            fail_mark(&ld, SPT_EMODEL, mk, "malformed YAML: %s", yaml_problem(&parser));
        }
    } else {
        have_doc = 1;
        yaml_node_t *root = yaml_document_get_root_node(&ld.doc);
        if (!root) {
            fail_mark(&ld, SPT_EMODEL, (yaml_mark_t){0, 0, 0}, "the model file is empty");
        } else if (read_model(&ld, root) == 0) {
            /* One model per file: a second document is a mistake, not an extension. */
            yaml_document_t next;
            if (!yaml_parser_load(&parser, &next)) {
                fail_mark(&ld, SPT_EMODEL, parser.problem_mark, "malformed YAML: %s",
                          yaml_problem(&parser));
            } else {
                yaml_node_t *r2 = yaml_document_get_root_node(&next);
                if (r2)
                    fail(&ld, SPT_EMODEL, r2, "a second YAML document: a model file holds "
                         "one model");
                yaml_document_delete(&next);
            }
        }
    }
    if (have_doc)
        yaml_document_delete(&ld.doc);
    yaml_parser_delete(&parser);
    free(ld.listed_name);
    free(ld.listed_parent);
    free(ld.listed_node);
    free(ld.listed_slot);
    free(ld.tol_key);
    if (ld.status) {
        spt_model_free(ld.m);
        return NULL;
    }
    return ld.m;
}

spt_model *spt_load_model(const char *path, spt_error *err)
{
    spt_error local;
    if (!err)
        err = &local;
    spti_error_clear(err);
    if (!path)
        return load_failed(err, SPT_EINVAL, "no model file given");
    spti_error_source(err, path);
    FILE *f = fopen(path, "rb");
    if (!f) {
        spti_error_set(err, SPT_EINVAL, 0, 0, "cannot open: %s", strerror(errno));
        return NULL;
    }
    /* one byte beyond the limit is enough to refuse the file: /dev/zero or a pipe that
     * never ends is read no further */
    size_t len = 0, cap = 4096, most = (size_t)SPT_MAX_FILE_BYTES + 1;
    char *text = malloc(cap);
    int failed = !text;
    while (!failed && len < most) {
        if (len == cap) {
            size_t ncap = cap * 2 < most ? cap * 2 : most;
            char *nt = realloc(text, ncap);
            if (!nt) {
                failed = 1;
                break;
            }
            text = nt;
            cap = ncap;
        }
        size_t got = fread(text + len, 1, cap - len, f);
        len += got;
        if (got == 0)
            break;
    }
    int read_error = ferror(f), saved = errno;
    fclose(f);
    if (failed || read_error) {
        free(text);
        spti_error_set(err, failed ? SPT_ENOMEM : SPT_EINVAL, 0, 0, "cannot read: %s",
                       failed ? "out of memory" : strerror(saved));
        return NULL;
    }
    spt_model *m = spt_load_model_text(text, len, path, err);
    free(text);
    return m;
}
