# Paper Fig. 6: std of the simple pendulum's natural frequency for T = 3, 6, 12 %.
# Left: the whole sweep (the paper's axes); right: a zoom on the critical speed.
load FIGDIR."/common.gp"
load OUT."/simple_critical.gp"
set output OUT."/fig06_simple_std_tolerances.png"
T3 = OUT."/simple_T3.csv"; T6 = OUT."/simple_T6.csv"; T12 = OUT."/simple_T12.csv"
stats T12 using "Omega":(column("quad_std1")) name "Q" nooutput
stats T12 using "Omega":(column("std1")) name "F" nooutput
ymax = 1.5*Q_max_y
set multiplot title sprintf("Rotating simple pendulum: std of the natural frequency vs spin speed, T = 3, 6, 12 %% (paper Fig. 6)\n{/*0.85 design variable L = 1 m ± T (normal, 99.73 %% inside). Solid: first order (proposed, the paper's curves); dashed: quadrature reference (exact).}\n{/*0.85 std axis clipped at %.2f rad/s: first order peaks at %.2f rad/s (T = 12 %%, Ω = %.2f) on this 0.01 rad/s grid, and diverges at Ω_c}", ymax, F_max_y, F_pos_max_y)
set tmargin 5
set ylabel "std of ω (rad/s)"
set yrange [0:ymax]
set key left top Left reverse samplen 2 font ",10"
@mark_critical
set origin 0, 0; set size 0.6, 0.94
plot T3  using "Omega":"std1" with lines ls 1 title "first order, T = 3 %", \
     T6  using "Omega":"std1" with lines ls 5 title "first order, T = 6 %", \
     T12 using "Omega":"std1" with lines ls 6 title "first order, T = 12 %", \
     T3  using "Omega":(column("quad_std1")) with lines lc rgb "#1f4e9c" lw 1.8 dt (5,3) title "quadrature, T = 3 %", \
     T6  using "Omega":(column("quad_std1")) with lines lc rgb "#ff7f0e" lw 1.8 dt (5,3) title "quadrature, T = 6 %", \
     T12 using "Omega":(column("quad_std1")) with lines lc rgb "#9467bd" lw 1.8 dt (5,3) title "quadrature, T = 12 %"

@find_instability
ZOOM = (Oc == Oc) ? Oc : Wc(1.0)
unset key
set ylabel ""
set xrange [ZOOM - 0.4 : ZOOM + 0.4]
crit_xmin = ZOOM - 0.4; crit_xmax = ZOOM + 0.4
@mark_critical
set xtics 0.1; set mxtics 2
set xlabel sprintf("Ω (rad/s), zoom on %.2f ± 0.4", ZOOM)
set origin 0.6, 0; set size 0.4, 0.94
replot
unset multiplot
