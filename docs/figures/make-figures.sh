#!/usr/bin/env bash
# Redraw the paper's figures and its CPU-time tables (issue 4, item 6).
#
#   docs/figures/make-figures.sh [BUILD_DIR]        # from the project root; default: build
#   make figures                                    # the same, BUILD_DIR = $(BUILD)
#
# 1. runs BUILD_DIR/spintol to write the data, BUILD_DIR/figures/*.csv;
# 2. draws them with gnuplot (docs/figures/*.gp) into BUILD_DIR/figures/*.png: the
#    paper's Figs 2-6 (rotating simple pendulum, design variable L) and 8-12 (rotating
#    double pendulum, design variable L1), and first_order_trust.png for the README;
#    campbell_gyroscopic_rotor.png, the Campbell diagram of the gyroscopic rotor
#    (examples/gyroscopic_rotor.yaml), is drawn by `spintol campbell` itself (its
#    resonances in campbell_gyroscopic_rotor.txt);
# 3. writes BUILD_DIR/figures/tables.md: the paper's Tables 1-2 (wall seconds of the
#    first-order sweep and of Monte Carlo over the same sweep, and their ratio),
#    measured here in this run, next to the paper's numbers.
#
# Tolerances: normal, 99.73 % of parts inside (sigma = T/3), T = 3 % unless a figure
# varies it.  The timed runs go first, one after the other, with nothing else running;
# the untimed ones then run two at a time.
#
# Environment (all optional):
#   MC_SAMPLES  Monte-Carlo samples per speed           (3000, the paper's)
#   MC_SEED     Monte-Carlo seed                        (1)
#   MC_THREADS  threads of the timed Monte-Carlo sweeps (1: Tables 1-2 compare one
#               thread with one thread; their output is also what the figures plot)
#   QUAD_NODES  quadrature nodes per design variable    (16)
#   REPEAT_SHORT  runs of each short timed command (the first-order and quadrature
#               sweeps, milliseconds), of which the fastest counts (5); Monte Carlo
#               runs once
#   JOBS        untimed runs and gnuplot scripts at a time (2)
set -euo pipefail

BUILD=${1:-build}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
SPINTOL=$BUILD/spintol
OUT=$BUILD/figures
MC_SAMPLES=${MC_SAMPLES:-3000}
MC_SEED=${MC_SEED:-1}
MC_THREADS=${MC_THREADS:-1}
QUAD_NODES=${QUAD_NODES:-16}
JOBS=${JOBS:-2}
SIMPLE=examples/simple_pendulum.yaml
ROTOR=examples/gyroscopic_rotor.yaml  # the disk on a gimbal of shared/checks/05, with tolerances
DOUBLE_SRC=examples/double_pendulum.yaml
DOUBLE=$OUT/double_pendulum_L1.yaml
SWEEP=0:6:0.01                     # the paper's sweep: 601 speeds
LOG=$OUT/make-figures.log

die() { echo "make-figures: $*" >&2; exit 1; }
[ -x "$SPINTOL" ] || die "no $SPINTOL: run make first"
if [ ! -f "$SIMPLE" ] || [ ! -f "$DOUBLE_SRC" ]; then die "run from the project root (no $SIMPLE)"; fi
command -v gnuplot >/dev/null || die "no gnuplot: apt-get install gnuplot-nox (make deps)"
mkdir -p "$OUT"
: > "$LOG"; rm -f "$LOG".*
T_START=$(date +%s.%N)

# ------------------------------------------------------------------ running spintol --
# spintol exits 3 when some speed failed: the row's undefined fields are empty and the
# plots skip them, so that is a warning; anything else is fatal.
check_rc() { # RC ERRFILE OUTPUT COMMAND...
    local rc=$1 err=$2 out=$3; shift 3
    case $rc in
    0) ;;
    3) echo "make-figures: warning: some speeds failed in $out (empty fields): $*" | tee -a "$LOG" >&2 ;;
    *) cat "$err" >&2; die "exit status $rc: $*" ;;
    esac
}

run() { # OUTPUT spintol-ARGS...: the command's stdout into OUTPUT (complete or not at
        # all), its messages into the log
    local out=$1 rc=0 err; shift
    err=$LOG.$(basename "$out")
    echo "+ $SPINTOL $* > $out" >> "$err"
    "$SPINTOL" "$@" > "$out.tmp" 2>> "$err" || rc=$?
    check_rc $rc "$err" "$out" "$SPINTOL" "$@"
    mv -f "$out.tmp" "$out"
}

declare -A WALL CPU
timed() { # NAME REPEAT OUTPUT spintol-ARGS...: run alone REPEAT times; the fastest
          # run's wall seconds (date +%s.%N around the command) and CPU seconds (user +
          # sys, bash time) into WALL[NAME], CPU[NAME]
    local name=$1 rep=$2 out=$3 rc r tf=$OUT/.time.$1 err=$LOG.$1 t0 t1 user sys w; shift 3
    local TIMEFORMAT='%3R %3U %3S'
    WALL[$name]=; CPU[$name]=
    for ((r = 1; r <= rep; r++)); do
        echo "+ (timed, run $r of $rep) $SPINTOL $* -o $out" >> "$LOG"
        rc=0
        t0=$(date +%s.%N)
        { time "$SPINTOL" "$@" -o "$out" 2> "$err"; } 2> "$tf" || rc=$?
        t1=$(date +%s.%N)
        cat "$err" >> "$LOG"
        check_rc $rc "$err" "$out" "$SPINTOL" "$@"
        read -r _ user sys < "$tf"
        w=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.3f", b - a }')
        if [ -z "${WALL[$name]}" ] || awk -v a="$w" -v b="${WALL[$name]}" 'BEGIN { exit !(a < b) }'; then
            WALL[$name]=$w
            CPU[$name]=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.3f", u + s }')
        fi
    done
    rm -f "$err" "$tf"
    printf 'make-figures: %-14s %8s s wall %8s s CPU%s\n' "$name" "${WALL[$name]}" "${CPU[$name]}" \
        "$( [ "$rep" -gt 1 ] && echo " (fastest of $rep)")" | tee -a "$LOG"
}

# The double pendulum's design variable is L1 (the upper bar) alone, 3 %: the example
# model also gives L2 a tolerance, so the figures use a copy of it whose tolerances
# block holds only L1's (a tolerance of 0 on L2 would still count as a second design
# variable for the quadrature's tensor product).
awk '/^tolerances:/ { skip = 1; next }
     skip && /^[^ #]/ { skip = 0 }
     !skip { print }
     END { print "tolerances:          # make-figures: the design variable is L1 alone"
           print "  L1: 3%" }' "$DOUBLE_SRC" > "$DOUBLE"
"$SPINTOL" check "$DOUBLE" > /dev/null 2>> "$LOG" || die "the derived model $DOUBLE does not load"

MC=(--mc "$MC_SAMPLES" --seed "$MC_SEED")
LOADAVG=$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo "?")
echo "make-figures: timed sweeps (0 to 6 rad/s, 601 speeds; Monte Carlo $MC_SAMPLES samples, $MC_THREADS thread(s) for the tables and the figures)"
REP=${REPEAT_SHORT:-5}
timed start       "$REP" "$OUT/start.csv"       sweep "$SIMPLE" --omega 0:0:1 --tol L=3%
timed simple_fo   "$REP" "$OUT/simple_fo.csv"   sweep "$SIMPLE" --omega $SWEEP --tol L=3%
timed simple_mc   1      "$OUT/simple_mc.csv"   sweep "$SIMPLE" --omega $SWEEP --tol L=3% "${MC[@]}" --threads "$MC_THREADS"
timed simple_quad "$REP" "$OUT/simple_T3.csv"   sweep "$SIMPLE" --omega $SWEEP --tol L=3% --quadrature "$QUAD_NODES"
timed double_fo   "$REP" "$OUT/double_fo.csv"   sweep "$DOUBLE" --omega $SWEEP
timed double_mc   1      "$OUT/double_mc.csv"   sweep "$DOUBLE" --omega $SWEEP "${MC[@]}" --threads "$MC_THREADS"
timed double_quad "$REP" "$OUT/double_quad.csv" sweep "$DOUBLE" --omega $SWEEP --quadrature "$QUAD_NODES"
rm -f "$OUT/start.csv"

echo "make-figures: untimed runs"
pids=()
wait_some() { # keep at most JOBS background jobs
    while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n || true; done
}
spawn() { wait_some; run "$@" & pids+=($!); }
spawn "$OUT/simple_T6.csv"  sweep "$SIMPLE" --omega $SWEEP --tol L=6%  --quadrature "$QUAD_NODES"
spawn "$OUT/simple_T12.csv" sweep "$SIMPLE" --omega $SWEEP --tol L=12% --quadrature "$QUAD_NODES"
# near the critical speed: a fine first-order + quadrature sweep, and Monte Carlo on
# a coarser one (with the quadrature in the same file, for the ratios)
spawn "$OUT/simple_trust.csv"    sweep "$SIMPLE" --omega 3.6:4.1:0.0005 --tol L=3% --quadrature "$QUAD_NODES"
spawn "$OUT/simple_trust_mc.csv" sweep "$SIMPLE" --omega 3.6:4.1:0.01 --tol L=3% --quadrature "$QUAD_NODES" "${MC[@]}" --threads 1
spawn "$OUT/simple_critical.csv" critical "$SIMPLE" --omega 0:6 --order 1 --tol L=3% --csv
spawn "$OUT/double_critical.csv" critical "$DOUBLE" --omega 0:6 --order 1 --csv
spawn "$OUT/governor.csv"        sweep examples/porter_governor.yaml --omega 13:60:0.1
# the Campbell diagram of the gyroscopic rotor: the picture (gnuplot, run by spintol) and
# its resonances on stdout
spawn "$OUT/campbell_gyroscopic_rotor.txt" campbell "$ROTOR" --omega 0:150:0.5 --orders 1,2,3 \
    -o "$OUT/campbell_gyroscopic_rotor.png"
rc=0; for p in "${pids[@]}"; do wait "$p" || rc=1; done
cat "$LOG".* >> "$LOG" 2>/dev/null || true; rm -f "$LOG".*
[ $rc = 0 ] || die "an untimed run failed (see above and $LOG)"

# The Monte-Carlo files get the quadrature reference's columns (same speeds, same
# tolerances), so that a plot can take differences row by row.
add_quad() { # MC_CSV QUAD_CSV OUT_CSV
    awk -F, -v OFS=, '
    FNR == 1 { for (i = 1; i <= NF; i++) h[FILENAME, $i] = i }
    NR == FNR { if (FNR == 1) { nq = 0; for (i = 1; i <= NF; i++) if ($i ~ /^quad_/) qc[++nq] = i }
                row[FNR] = $0; om[FNR] = $h[FILENAME, "Omega"]; for (k = 1; k <= nq; k++) q[FNR, k] = $qc[k]
                if (FNR == 1) for (k = 1; k <= nq; k++) qn[k] = $qc[k]
                next }
    { line = $0
      if (FNR > 1 && (om[FNR] == "" || ($1 - om[FNR])^2 > 1e-20)) { print "make-figures: speeds differ at row " FNR > "/dev/stderr"; exit 1 }
      for (k = 1; k <= nq; k++) line = line OFS (FNR == 1 ? qn[k] : q[FNR, k])
      print line }' "$2" "$1" > "$3"
}
add_quad "$OUT/simple_mc.csv" "$OUT/simple_T3.csv" "$OUT/simple_mc_quad.csv"
add_quad "$OUT/double_mc.csv" "$OUT/double_quad.csv" "$OUT/double_mc_quad.csv"

# Critical speeds -> gnuplot arrays (columns by name: kind,mode,order,Omega,std).
crit_gp() { # CSV -> gnuplot
    awk -F, '
    NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    NF > 1 {
        n++; om[n] = $c["Omega"]; sd[n] = $c["std"]
        k = $c["kind"]; m = $c["mode"]; o = $c["order"] + 0
        sig = (sd[n] == "") ? "" : sprintf("\\nσ = %.3f", sd[n])
        if (k ~ /^inst/) { kind[n] = 1; lab[n] = sprintf("λ_%d = 0\\nat %.4f%s", m, om[n], sig) }
        else { kind[n] = 2; lab[n] = sprintf("ω_%d = %sΩ\\nat %.4f%s", m, (o == 1 ? "" : o " "), om[n], sig) }
        if (sd[n] == "") sd[n] = "NaN"
    }
    END {
        for (i = 2; i <= n; i++)        # by speed
            for (j = i; j > 1 && om[j] + 0 < om[j - 1] + 0; j--) {
                t = om[j]; om[j] = om[j - 1]; om[j - 1] = t; t = sd[j]; sd[j] = sd[j - 1]; sd[j - 1] = t
                t = kind[j]; kind[j] = kind[j - 1]; kind[j - 1] = t; t = lab[j]; lab[j] = lab[j - 1]; lab[j - 1] = t
            }
        printf "# from %s\ncrit_n = %d\n", FILENAME, n
        if (n == 0) exit
        printf "array crit_omega[%d]; array crit_std[%d]; array crit_kind[%d]; array crit_label[%d]\n", n, n, n, n
        for (i = 1; i <= n; i++)
            printf "crit_omega[%d] = %s; crit_std[%d] = %s; crit_kind[%d] = %d; crit_label[%d] = \"%s\"\n",
                   i, om[i], i, sd[i], i, kind[i], i, lab[i]
    }' "$1"
}
crit_gp "$OUT/simple_critical.csv" > "$OUT/simple_critical.gp"
crit_gp "$OUT/double_critical.csv" > "$OUT/double_critical.gp"

# ------------------------------------------------------------------------- gnuplot --
echo "make-figures: gnuplot"
FIGS=(fig02_simple_equilibrium fig03_simple_frequency fig04_simple_mean fig05_simple_std
      fig06_simple_std_tolerances fig08_double_equilibrium fig09_double_campbell
      fig10_double_mean fig11_double_std1 fig12_double_std2 first_order_trust governor)
plot() { # FIG: one gnuplot script, its messages to the log
    gnuplot -e "OUT='$OUT'; FIGDIR='$HERE'; MC_N=$MC_SAMPLES" "$HERE/$1.gp" 2>> "$LOG.$1" ||
        { cat "$LOG.$1" >&2; die "gnuplot failed on $HERE/$1.gp"; }
}
pids=()
for f in "${FIGS[@]}"; do wait_some; plot "$f" & pids+=($!); done
for p in "${pids[@]}"; do wait "$p" || die "a gnuplot script failed (see $LOG)"; done
cat "$LOG".* >> "$LOG" 2>/dev/null || true; rm -f "$LOG".*
for f in "${FIGS[@]}" campbell_gyroscopic_rotor; do
    [ -s "$OUT/$f.png" ] || die "gnuplot wrote no $OUT/$f.png"
done

# ------------------------------------------------------------------------ tables.md --
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.0f", a / b; else print "n/a" }'; }
net() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.3f", a - b }'; }
CPUINFO=$(awk -F': ' '/^model name/ { print $2; exit }' /proc/cpuinfo 2>/dev/null || true)
THREADS="$MC_THREADS thread"; [ "$MC_THREADS" = 1 ] || THREADS="${THREADS}s"
table() { # SYSTEM PAPER_PROPOSED PAPER_MC PAPER_RATIO
    local fo=${WALL[$1_fo]} mc=${WALL[$1_mc]} st=${WALL[start]}
    cat <<EOF
| method | wall (s), here | CPU (s), here | paper (s) |
|---|---|---|---|
| proposed (first-order sweep) | $fo | ${CPU[$1_fo]} | $2 |
| Monte Carlo, $MC_SAMPLES samples, $THREADS | $mc | ${CPU[$1_mc]} | $3 |
| **ratio Monte Carlo / proposed** | **$(ratio "$mc" "$fo")** | **$(ratio "${CPU[$1_mc]}" "${CPU[$1_fo]}")** | **$4** |
| ratio net of the process start ($st s) | $(ratio "$(net "$mc" "$st")" "$(net "$fo" "$st")") | | |
| *not in the paper:* quadrature reference, $QUAD_NODES nodes | ${WALL[$1_quad]} | ${CPU[$1_quad]} | |
EOF
}
{
cat <<EOF
# The paper's Tables 1-2, measured on this machine

Written by \`docs/figures/make-figures.sh\` on $(date -u '+%Y-%m-%d %H:%M UTC') with \`$SPINTOL\`, on
${CPUINFO:-this machine} ($(nproc) cores; load average $LOADAVG when the timings started).
The paper's sweep: 0 to 6 rad/s in steps of 0.01 (601 speeds), tolerance 3 %,
normal (99.73 % of parts inside). Wall seconds from \`date +%s.%N\` around each
\`spintol sweep\` command, the whole process (start, model load, sweep, CSV output);
CPU seconds (user + sys) from bash \`time\`. The timed commands ran one after
another, before anything else this script starts; Monte Carlo ($MC_SAMPLES samples per
speed, seed $MC_SEED, **$THREADS**, each sample a full equilibrium and eigen solve) ran
once, the millisecond-long sweeps $REP times each, of which the fastest counts. The
process start is a one-speed sweep. The paper's times are from a Pentium PC.

## Table 1: rotating simple pendulum (design variable L)

$(table simple 1.328 1565.797 1179)

## Table 2: rotating double pendulum (design variable L1; L2 exact)

$(table double 11.297 "15979 (4.4386 h)" 1414)

The quadrature reference uses $QUAD_NODES Gauss-Hermite nodes per speed, and the split
rule (about 10 x $QUAD_NODES solves, \`spintol sweep --help\`) where the critical value of
the design variable lies within its distribution; it is exact across the critical
speed, where first order is not (see first_order_trust.png).
EOF
} > "$OUT/tables.md"

T_END=$(date +%s.%N)
echo "make-figures: wrote $OUT/tables.md and $((${#FIGS[@]} + 1)) PNGs in $OUT ($(awk -v a="$T_START" -v b="$T_END" 'BEGIN { printf "%.1f", b - a }') s)"
