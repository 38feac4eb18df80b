/* The fixture catalogue: every model the suites and bench/ use, built through the public
 * API only (tests/fixtures.c).  Each fixture checks its own construction; when a step
 * fails it calls fx_fail, which the program using the catalogue defines (tests/main.c:
 * the test that asked for the fixture fails; bench/bench.c: the program exits), so that
 * this file needs no test framework. */
#ifndef SPT_TEST_FIXTURES_H
#define SPT_TEST_FIXTURES_H

#include <stddef.h>

#include "spintol.h"

/* A fixture could not be built: report FILE:LINE and the printf-style message, and do
 * not return. */
_Noreturn void fx_fail(const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Standard gravity, the models' default (along -z). */
#define FX_G 9.80665

/* ------------------------------------------------------------ building blocks ---- */

/* The spinning shaft's joint: "spin", revolute about z from the ground, prescribed to
 * turn at Omega.  Callers change what their shaft does differently. */
void fx_spin_joint(spt_model *m, spt_joint *j);
/* Body 1, "shaft", on that joint (source location 1:1); returns 1. */
int fx_shaft(spt_model *m);
/* A free revolute joint `name` about y on `parent`; everything else at its default. */
void fx_hinge(spt_joint *j, const char *name, int parent);
/* A uniform rod of `mass` and `length` hanging from the body's origin along -z. */
void fx_hanging_rod(spt_model *m, int body, spt_expr mass, spt_expr length);
/* An expression from text (the fixture fails on a parse error). */
spt_expr fx_expr(spt_model *m, const char *text);
/* spt_model_finalize, which must succeed. */
void fx_finalize(spt_model *m);

/* The spinning shaft as a model file writes it, for YAML fixtures. */
#define FX_YAML_SHAFT                                                                      \
    "  - name: shaft\n"                                                                    \
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"

/* A disk (diametral Id, polar Ip) on a two-hinge gimbal with torsion springs k, no
 * gravity (the numbers of shared/checks/05-gyroscopic-disk.sh).  Spinning: the shaft
 * spins and carries the gimbal (the springs turn with it); fixed: the gimbal hangs from
 * the ground and the disk spins in it (inertial coordinates). */
#define FX_YAML_DISK_SPINNING                                                             \
    "gravity: [0, 0, 0]\n"                                                                \
    "parameters: {k: 500, Id: 0.05, Ip: 0.08}\n"                                          \
    "bodies:\n"                                                                           \
    "  - name: shaft\n"                                                                   \
    "    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}\n"            \
    "  - name: gimbal\n"                                                                  \
    "    joint: {name: tx, parent: shaft, axis: [1, 0, 0], stiffness: k}\n"               \
    "  - name: disk\n"                                                                    \
    "    joint: {name: ty, parent: gimbal, axis: [0, 1, 0], stiffness: k}\n"              \
    "    inertia: {mass: 3, com: [0, 0, 0], I: [Id, Id, Ip, 0, 0, 0]}\n"

#define FX_YAML_DISK_FIXED                                                                \
    "gravity: [0, 0, 0]\n"                                                                \
    "parameters: {k: 500, Id: 0.05, Ip: 0.08}\n"                                          \
    "bodies:\n"                                                                           \
    "  - name: gimbal\n"                                                                  \
    "    joint: {name: tx, parent: ground, axis: [1, 0, 0], stiffness: k}\n"              \
    "  - name: housing\n"                                                                 \
    "    joint: {name: ty, parent: gimbal, axis: [0, 1, 0], stiffness: k}\n"              \
    "  - name: disk\n"                                                                    \
    "    joint: {name: spin, parent: housing, axis: [0, 0, 1], speed: Omega}\n"           \
    "    inertia: {mass: 3, com: [0, 0, 0], I: [Id, Id, Ip, 0, 0, 0]}\n"

/* ---------------------------------------------------------------------- models ---- */

/* The paper's simple pendulum: a uniform rod (parameters "m" = mass, "L" = L; body
 * "bar" on hinge "theta" about y) on the spinning shaft.  Finalized. */
spt_model *fx_pendulum(double mass, double L);

/* The paper's pendulums: nbars uniform 3 kg, 1 m bars (parameter "m"; lengths "L1",
 * "L2", ...; bodies "bar1", ... on hinges "theta1", ... about y), each hinged at the tip
 * of the previous one.  nbars = 1 is fx_pendulum(3, 1), with its names.  Finalized. */
spt_model *fx_paper_pendulum(int nbars);

/* The non-planar 3-D mechanism of the derivative tests: a shaft spinning about z at
 * Omega (gravity -z), then a chain of three bodies:
 *   A  revolute about [0.3, 1, 0.2] of a turned joint frame, torsional spring k1
 *      (rest 0.117); a rod of length L1 and a rigid body with a full inertia tensor;
 *   B  revolute about [1, -0.4, 0.5], hinged near A's tip at [0.1 + a/2, ...L1...],
 *      spring k2 (rest -0.083); a point mass mB, a rod and a rigid body;
 *   C  prismatic along [0.2, 0.5, -1], linear spring kp (rest 0.043); a point mass
 *      and a rigid body.
 * Named parameters: L1, mB, k2, a, kp, c (a damper c on A, c/2 on C; nominal
 * `damping`).  shaft_free: the shaft joint is a free coordinate (free index 0) instead
 * of moving at Omega, so that the joint-space mass matrix of the whole tree is
 * available.  o NULL: the prescribed shaft, no damping.  Finalized. */
typedef struct {
    int shaft_free;
    double damping;
} fx_model3d_options;

spt_model *fx_model3d(const fx_model3d_options *o);

/* Free coordinates of the 3-D model (prescribed shaft), a nominal speed at which its
 * equilibrium is stable and off-axis, and a configuration that is no equilibrium, away
 * from every symmetry. */
#define FX_MODEL3D_NFREE 3
#define FX_MODEL3D_OMEGA 2.385
extern const double fx_model3d_q[FX_MODEL3D_NFREE];

/* A chain of n links on the spinning shaft (parameters "m" = 0.731, "L" = 0.5, "k" =
 * 25; bodies "link1", ... on joints "q1", ...): uniform rods hinged end to end, axes
 * alternating between y and x so that the chain is not planar, each joint with a
 * torsional spring k.  Finalized. */
spt_model *fx_chain(int n);

/* The Porter governor of examples/porter_governor.yaml, built through the C API
 * (spt_add_loop): balls "m" on arms of length "l" ("a1", "a2"), sleeve "M" ("s"),
 * massless links ("b1", "b2") closed on the balls by the ball loops "ball1", "ball2".
 * 5 free joints, 6 constraint equations of rank 4: 1 degree of freedom.  Finalized. */
spt_model *fx_porter(double m_ball, double M_sleeve, double l_arm);

/* ------------------------------------------------------------------ workspaces ---- */

/* A workspace of m at the speed omega, q at the joints' initial values. */
spt_data *fx_data_at(const spt_model *m, double omega);
/* The same, solved: its stable equilibrium and modes (default options). */
spt_data *fx_equilibrium_at(const spt_model *m, double omega);
/* Set d's coordinates to q (n values) and linearize there (need not be an
 * equilibrium); fx_stiffness_at and fx_mass_at copy K̂ or M̂ (n x n) out. */
void fx_linearize_at(spt_data *d, const double *q);
void fx_stiffness_at(spt_data *d, const double *q, double *K);
void fx_mass_at(spt_data *d, const double *q, double *M);

/* A manufacturing tolerance of ±T relative (0.03 = 3 %), normal, on the named parameter
 * (which must exist). */
spt_tolerance fx_tolerance(const spt_model *m, const char *param, double T);

/* Tolerances every statistics call must reject, for a model with the parameter `param`:
 * on a parameter that does not exist (index 100, and -1), a negative and a NaN tol, an
 * unknown distribution; `named` is what the message must name (the index, or 'param'). */
typedef struct {
    spt_tolerance t;
    char named[40];
} fx_bad_tolerance;
#define FX_NBAD_TOLERANCES 5
void fx_bad_tolerances(const spt_model *m, const char *param,
                       fx_bad_tolerance bad[FX_NBAD_TOLERANCES]);

/* ----------------------------------------------------------------------- files ---- */

/* A model from YAML text ("test.yaml" in messages) or from a file; it must load. */
spt_model *fx_load_text(const char *text);
spt_model *fx_load_file(const char *path);
/* The whole of a file, terminated (free it), or NULL if it cannot be read. */
char *fx_read_file(const char *path);
/* Write text to dir/name; the path into path (len bytes). */
void fx_write_file(const char *dir, const char *name, const char *text, char *path, size_t len);

/* ------------------------------------------------------------- the command ---- */

/* The spintol binary: $SPINTOL, or build/spintol. */
const char *fx_spintol(void);
/* A new scratch directory into dir (64 bytes), and its removal with everything in it. */
void fx_scratch(char dir[64]);
void fx_scratch_remove(const char *dir);
/* Run "spintol ARGS" through the shell (stdin /dev/null), its stdout and stderr through
 * files in dir; *out and *err (if not NULL) get them (free them).  Returns the exit
 * status, or 128 + signal. */
int fx_run(const char *dir, const char *args, char **out, char **err);

#endif
