#!/usr/bin/env bash
# make check-exports BUILD=dir: the static library defines no global symbol outside the
# spt_ (public) and spti_ (internal) prefixes, and the shared library exports exactly
# the functions the public headers declare (as Jansson's check-exports).
build=${1:-build}
cd "$(dirname "$0")/../.." || exit 2
fail=0
bad=$(nm -g --defined-only "$build/libspintol.a" | awk 'NF == 3 {print $3}' | grep -vE '^spti?_' | sort -u)
if [ -n "$bad" ]; then
    echo "libspintol.a defines unprefixed globals:"; printf '  %s\n' $bad; fail=1
fi
exported=$(nm -D --defined-only "$build/libspintol.so" | awk '{print $3}' | sort -u)
declared=$(cat include/*.h | tr -s ' \t' '\n\n' | grep -oE '^\**spt_[A-Za-z0-9_]+\(' | tr -d '*(' | sort -u)
extra=$(comm -23 <(printf '%s\n' $exported) <(printf '%s\n' $declared))
missing=$(comm -13 <(printf '%s\n' $exported) <(printf '%s\n' $declared))
if [ -n "$extra" ]; then
    echo "libspintol.so exports what no public header declares:"; printf '  %s\n' $extra; fail=1
fi
if [ -n "$missing" ]; then
    echo "declared in include/ but not exported by libspintol.so:"; printf '  %s\n' $missing; fail=1
fi
[ $fail = 0 ] && echo "exports: $(printf '%s\n' $exported | wc -l) public functions, no stray global"
exit $fail
