# Shared settings of the figure scripts (loaded first by each docs/figures/figNN*.gp).
# make-figures.sh runs each script as
#   gnuplot -e "OUT='build/figures'; FIGDIR='docs/figures'; MC_N=3000" docs/figures/fig05_simple_std.gp
# OUT holds the CSVs written by spintol and receives the PNGs.

if (!exists("OUT"))    OUT = "build/figures"
if (!exists("FIGDIR")) FIGDIR = "docs/figures"
if (!exists("MC_N"))   MC_N = 3000

# pngcairo (anti-aliased) when this gnuplot has it, the libgd png terminal otherwise
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
    set terminal pngcairo enhanced size 1000,640 font "Sans,11" linewidth 1.3
} else {
    set terminal png enhanced size 1000,640 font "DejaVuSans,10" linewidth 1.3
}

# spintol writes CSV with a header row; a failed speed (or a quadrature that did not
# converge) leaves empty fields: skip them.  Columns are addressed by name only.
set datafile separator ","
set datafile columnheaders
set datafile missing ""
# using "Omega":"std1" skips a missing field (and joins the line across it);
# column("std1") in an expression gives NaN there (and breaks the line).

set grid lc rgb "#dddddd" lw 0.8
set border lw 1
set key box opaque Left reverse samplen 2.5 spacing 1.15 width 1
set xlabel "spin speed Ω (rad/s)"
set xrange [0:6]
set xtics 0.5
set mxtics 5

# Line styles: 1 first order (the paper's proposed method), 2 Monte Carlo, 3 quadrature
# reference, 4 closed form; 5.. extra curves (tolerances, second mode)
set style line 1 lc rgb "#1f4e9c" lw 2 dt 1            # first order
set style line 2 lc rgb "#d62728" lw 1.2 dt 1 pt 7 ps 0.35  # Monte Carlo
set style line 3 lc rgb "#111111" lw 1.6 dt (6,4)      # quadrature reference
set style line 4 lc rgb "#2ca02c" lw 2.5 dt (2,3)      # closed form (analytical)
set style line 5 lc rgb "#ff7f0e" lw 2 dt 1
set style line 6 lc rgb "#9467bd" lw 2 dt 1
set style line 7 lc rgb "#8c564b" lw 2 dt 1
set style fill transparent solid 0.25 noborder
MCBAND = "#f4a3a3"       # colour of the Monte-Carlo ±2 standard-error band

# The simple pendulum's closed form (DESIGN Sec. 7), uniform bar of length L, g as in
# the paper.  Below the critical speed the bar hangs on the axis; above it
# cos θ* = 3g/(2LΩ²) and ω = Ω sin θ*.
g0 = 9.80665
Wc(L) = sqrt(3*g0/(2*L))
theta_cf(W, L) = (W < Wc(L)) ? 0 : acos(3*g0/(2*L*W**2))
omega_cf(W, L) = (W < Wc(L)) ? sqrt(3*g0/(2*L) - W**2) : W*sin(theta_cf(W, L))
set samples 2001

# Critical-speed markers: make-figures.sh turns `spintol critical ... --csv` into
# OUT/<system>_critical.gp, which defines crit_n and the arrays crit_omega, crit_std,
# crit_kind (1 instability, 2 resonance), crit_label.  @mark_critical draws a vertical
# line at each (dashed: instability, dash-dot: resonance), labelled above the plot
# with its speed and its first-order scatter (std) from the tolerances; with several
# (sorted by speed), the first label ends at its line and the last starts at it.
crit_n = 0
array crit_omega[1]; array crit_std[1]; array crit_kind[1]; array crit_label[1]
set tmargin 8
set title offset 0, 3
crit_xmin = 0; crit_xmax = 6    # mark only the critical speeds in this x range
crit_labels = 1                  # 0: lines only (zoom panels and insets)
mark_critical = "do for [ci = 1:crit_n] { unset arrow 100+ci; unset label 100+ci; \
    if (crit_omega[ci] >= crit_xmin && crit_omega[ci] <= crit_xmax) { \
    set arrow 100+ci from first crit_omega[ci], graph 0 to first crit_omega[ci], graph 1 nohead \
        lc rgb '#555555' lw 1.2 dt 2*crit_kind[ci] front; \
    if (crit_labels) { set label 100+ci crit_label[ci] at first crit_omega[ci], graph 1 center \
        offset 0, 2 font ',9' tc rgb '#333333' front; \
    if (crit_n > 1 && ci == 1) { set label 100+ci right offset -0.3, 2 }; \
    if (crit_n > 1 && ci == crit_n) { set label 100+ci left offset 0.3, 2 } } } }"
# Oc, Sc: the first instability (a mode's λ crossing 0) and its std; NaN if none
find_instability = "Oc = NaN; Sc = NaN; if (crit_n > 0) { do for [ci = crit_n:1:-1] { if (crit_kind[ci] == 1) { Oc = crit_omega[ci]; Sc = crit_std[ci] } } }"
