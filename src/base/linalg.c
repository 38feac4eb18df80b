/* LAPACK wrappers shared by the model checks and the statistics. */
#include <math.h>
#include <stdlib.h>

#include <lapacke.h>

#include "spintol.h"
#include "src/base/linalg.h"

int spti_sym_eigenvalues(int n, double *A, double *w)
{
    return LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'U', n, A, n, w) != 0;
}

int spti_psd_factor(int ntol, const double *R, double *F)
{
    int identity = 1;
    for (int j = 0; j < ntol; j++)
        for (int i = 0; i < ntol; i++) {
            F[i + (size_t)ntol * j] = R ? R[i + (size_t)ntol * j] : i == j;
            identity &= F[i + (size_t)ntol * j] == (i == j);
        }
    /* independent tolerances: F = I without an eigen-decomposition (cubic in ntol) */
    if (!R || ntol == 0 || identity)
        return SPT_OK;
    double *w = malloc((size_t)ntol * sizeof *w);
    if (!w)
        return SPT_ENOMEM;
    int info = LAPACKE_dsyev(LAPACK_COL_MAJOR, 'V', 'U', ntol, F, ntol, w);
    int status = info ? SPT_ELAPACK : SPT_OK;
    /* semi-definite to round-off: eigenvalues below -1e-10 are a real violation */
    for (int j = 0; j < ntol && !status; j++) {
        if (w[j] < -1e-10)
            status = SPT_EMODEL;
        double s = sqrt(fmax(w[j], 0));
        for (int i = 0; i < ntol; i++)
            F[i + ntol * j] *= s;
    }
    free(w);
    return status;
}
