/* The status codes' descriptions (spt_strerror). */
#include "spintol.h"

static const char *const status_text[] = {
    [SPT_OK] = "success",
    [SPT_EINVAL] = "invalid argument",
    [SPT_ENOMEM] = "out of memory",
    [SPT_ENAME] = "unknown or duplicate name",
    [SPT_EMODEL] = "invalid model",
    [SPT_EDOMAIN] = "expression is not finite",
    [SPT_ENOSTEADY] = "no steady state: the residual depends on the prescribed coordinates",
    [SPT_ENOCONV] = "Newton did not converge",
    [SPT_EMASS] = "mass matrix is not positive definite",
    [SPT_EASYM] = "stiffness matrix is not symmetric",
    [SPT_ESINGULAR] = "stiffness matrix is singular",
    [SPT_ELAPACK] = "LAPACK failure",
    [SPT_EDEFECTIVE] = "defective root: two roots meet, the derivative does not exist",
    [SPT_ELOOP] = "a closed loop cannot be closed",
    [SPT_ERANK] = "singular configuration: the loop constraints change rank",
};

const char *spt_strerror(int status)
{
    if (status < 0)
        status = -status;
    if (status >= (int)(sizeof status_text / sizeof *status_text))
        return "unknown status";
    return status_text[status];
}
