# Paper Fig. 4: mean of the simple pendulum's natural frequency for T = 3, 6, 12 %.
# Left: the whole sweep (the paper's axes); right: a zoom on the critical speed, the
# only place where the tolerance moves the mean visibly.
load FIGDIR."/common.gp"
load OUT."/simple_critical.gp"
set output OUT."/fig04_simple_mean.png"
set multiplot title "Rotating simple pendulum: mean natural frequency vs spin speed, T = 3, 6, 12 % (paper Fig. 4)\n{/*0.85 design variable L = 1 m ± T (normal, 99.73 % inside). First order (proposed): mean = ω(L_0) for every T.}\n{/*0.85 Analytical: the closed form at L_0 (green dots); the exact means are the quadrature reference (dashed)}"
set tmargin 5
set ylabel "mean natural frequency (rad/s)"
set yrange [0:6]
set key left bottom Left reverse samplen 2 font ",10"
@mark_critical
T3 = OUT."/simple_T3.csv"; T6 = OUT."/simple_T6.csv"; T12 = OUT."/simple_T12.csv"
set origin 0, 0; set size 0.6, 0.94
plot T3  using "Omega":"mean1" with lines ls 1 title "first order, every T", \
     omega_cf(x, 1.0) with lines ls 4 title "closed form ω(Ω, L_0)", \
     T3  using "Omega":(column("quad_mean1")) with lines ls 3 lc rgb "#111111" title "quadrature, T = 3 %", \
     T6  using "Omega":(column("quad_mean1")) with lines ls 3 lc rgb "#ff7f0e" title "quadrature, T = 6 %", \
     T12 using "Omega":(column("quad_mean1")) with lines ls 3 lc rgb "#9467bd" title "quadrature, T = 12 %"

@find_instability
ZOOM = (Oc == Oc) ? Oc : Wc(1.0)
unset key
set ylabel ""
set xrange [ZOOM - 0.4 : ZOOM + 0.4]
crit_xmin = ZOOM - 0.4; crit_xmax = ZOOM + 0.4
@mark_critical
set yrange [0:2]
set xtics 0.1; set mxtics 2
set xlabel sprintf("Ω (rad/s), zoom on %.2f ± 0.4", ZOOM)
set origin 0.6, 0; set size 0.4, 0.94
replot
unset multiplot
