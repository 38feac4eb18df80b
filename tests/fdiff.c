/* Central differences of a workspace's matrices (see tests/fdiff.h). */
#include <string.h>

#include <check.h>

#include "tests/fdiff.h"
#include "tests/fixtures.h"

void fd_matrix_in_q(spt_data *d, const double *q, double h, fd_matrix which, double *T)
{
    int n = spt_nfree(spt_data_model(d)), nn = n * n;
    ck_assert_int_le(n, FD_MAXN);
    double qk[FD_MAXN], Ap[FD_MAXN * FD_MAXN], Am[FD_MAXN * FD_MAXN];
    void (*matrix_at)(spt_data *, const double *, double *) =
        which == FD_MASS ? fx_mass_at : fx_stiffness_at;
    for (int k = 0; k < n; k++) {
        memcpy(qk, q, (size_t)n * sizeof *q);
        qk[k] = q[k] + h;
        matrix_at(d, qk, Ap);
        qk[k] = q[k] - h;
        matrix_at(d, qk, Am);
        for (int i = 0; i < nn; i++)
            T[i + nn * k] = (Ap[i] - Am[i]) / (2 * h);
    }
}
