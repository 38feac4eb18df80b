#!/usr/bin/env bash
# make check-layout: the stages include only what lies below them (docs/architecture.md).
#   ad/          nothing of src/
#   src/base/    nothing of the other stages; of OpenMP only `omp simd` (a loop's
#                vectorization, as skew.c's reductions: no threads, no runtime)
#   src/model/   base and ad only: no mechanics, solver, statistics, loader, OpenMP, YAML
#   src/mech/    model, base, ad: no LAPACK, OpenMP, YAML, solver or statistics
#   src/solve/   mech, model, base, ad: no statistics, loader, OpenMP, YAML
#   src/stats/   solve and below (the only users of OpenMP): no loader, YAML
#   src/io/      model, base and the public headers: no solver, statistics, OpenMP
#   src/cli/     the public headers (spintol.h, spintol_io.h) and its own files only
# Prints each violation as FILE:LINE: what, and exits 1 if there is any.
cd "$(dirname "$0")/../.." || exit 2
fail=0
# forbid FOLDER REGEX WHY: no line of FOLDER's files may match REGEX
forbid() {
    local hits
    hits=$(grep -nE "$2" -r "$1" --include='*.c' --include='*.h' 2>/dev/null)
    if [ -n "$hits" ]; then
        printf '%s\n' "$hits" | sed "s|\$|   <- $1 must not $3|"
        fail=1
    fi
}
inc='^[[:space:]]*#[[:space:]]*include[[:space:]]*'
omp="(${inc}<omp\.h>|#[[:space:]]*pragma[[:space:]]+omp)"
# any OpenMP construct but `omp simd` (the word simd, then a clause or the line's end)
threads="(${inc}<omp\.h>|#[[:space:]]*pragma[[:space:]]+omp[[:space:]]*($|[^s[:space:]]|s($|[^i])|si($|[^m])|sim($|[^d])|simd[^[:space:]]))"
forbid ad        "${inc}\"src/"                                   "include src/"
forbid src/base  "${inc}\"src/(model|mech|solve|stats|io|cli)/"  "include a stage above it"
forbid src/base  "$threads"                                      "use OpenMP but for omp simd"
forbid src/model "${inc}\"src/(mech|solve|stats|io|cli)/"        "include a stage above it"
forbid src/model "(${inc}<lapacke|${inc}<yaml\.h>)"              "call LAPACK or YAML directly (src/base/linalg.h)"
forbid src/model "$omp"                                          "use OpenMP"
forbid src/mech  "${inc}\"src/(solve|stats|io|cli)/"             "include a stage above it"
forbid src/mech  "(${inc}<lapacke|${inc}<yaml\.h>|$omp)"         "use LAPACK, YAML or OpenMP"
forbid src/solve "${inc}\"src/(stats|io|cli)/"                   "include a stage above it"
forbid src/solve "(${inc}<yaml\.h>|$omp)"                        "use YAML or OpenMP"
forbid src/stats "${inc}\"src/(io|cli)/"                         "include a stage above it"
forbid src/stats "${inc}<yaml\.h>"                               "use YAML"
forbid src/io    "${inc}\"src/(mech|solve|stats|cli)/"           "include the solver or statistics"
forbid src/io    "$omp"                                          "use OpenMP"
forbid src/cli   "${inc}\"(src/(base|model|mech|solve|stats|io)/|ad/)" "include internal headers (public ones only)"
forbid src/cli   "(${inc}<lapacke|${inc}<yaml\.h>|$omp)"         "use LAPACK, YAML or OpenMP"
[ $fail = 0 ] && echo "layout: every stage includes only what lies below it"
exit $fail
