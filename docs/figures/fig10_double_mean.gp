# Paper Fig. 10: means of the double pendulum's natural frequencies, T = 3 %.
# Left: the whole sweep (the paper's axes); right: a zoom on the critical speed, the
# only place where the mean of ω_1 moves visibly.
load FIGDIR."/common.gp"
load OUT."/double_critical.gp"
set output OUT."/fig10_double_mean.png"
DATA = OUT."/double_mc_quad.csv"
set multiplot title sprintf("Rotating double pendulum: mean natural frequencies vs spin speed (paper Fig. 10)\n{/*0.85 design variable L1 = 1 m ± 3 %% (normal, 99.73 %% inside), L2 = 1 m exact. First order (proposed): mean = ω_j(L1_0).}\n{/*0.85 Monte Carlo: %d samples per speed, band ±2 std/√N; dashed: quadrature reference (exact)}", MC_N)
set tmargin 5
set ylabel "mean natural frequency (rad/s)"
set yrange [0:*]
set key left top Left reverse samplen 2 font ",10"
@mark_critical
mcm(j) = column(sprintf("mc_mean%d", j))
mcs(j) = column(sprintf("mc_std%d", j))/sqrt(MC_N)
set origin 0, 0; set size 0.6, 0.94
MAIN = "plot for [j = 1:2] DATA using 'Omega':(mcm(j) - 2*mcs(j)):(mcm(j) + 2*mcs(j)) \
          with filledcurves fc rgb MCBAND title (j == 1 ? 'Monte Carlo ±2 std. errors' : ''), \
     for [j = 1:2] DATA using 'Omega':(mcm(j)) with lines ls 2 title (j == 1 ? 'Monte Carlo' : ''), \
     DATA using 'Omega':'mean1' with lines ls 1 title 'first order, ω_1', \
     DATA using 'Omega':'mean2' with lines ls 5 title 'first order, ω_2', \
     for [j = 1:2] DATA using 'Omega':(column(sprintf('quad_mean%d', j))) with lines ls 3 title (j == 1 ? 'quadrature (exact)' : '')"
@MAIN

@find_instability
ZOOM = (Oc == Oc) ? Oc : 2.6797
unset key
set ylabel ""
set xrange [ZOOM - 0.2 : ZOOM + 0.2]
set yrange [0:1.2]
crit_xmin = ZOOM - 0.2; crit_xmax = ZOOM + 0.2
@mark_critical
set xtics 0.05; set mxtics 5
set xlabel sprintf("Ω (rad/s), zoom on ω_1 at %.2f ± 0.2", ZOOM)
set origin 0.6, 0; set size 0.4, 0.94
@MAIN
unset multiplot
