# For the README: when is first order trustworthy?  Near the simple pendulum's critical
# speed, the ratio of the first-order std of ω to the exact (quadrature) std, and the
# share of parts past their own critical speed, for T = 3 %.
load FIGDIR."/common.gp"
load OUT."/simple_critical.gp"
set output OUT."/first_order_trust.png"
FINE = OUT."/simple_trust.csv"; MCF = OUT."/simple_trust_mc.csv"
@find_instability
if (Oc != Oc) { Oc = Wc(1.0) }
crit_xmin = 3.6; crit_xmax = 4.1
ratio(a, b) = (b > 0) ? a/b : NaN
# where first order is off by more than 10 %
stats FINE using (abs(ratio(column("std1"), column("quad_std1")) - 1) > 0.1 ? column("Omega") : NaN) name "BAD" nooutput
stats FINE using "Omega":(ratio(column("std1"), column("quad_std1"))) name "R" nooutput
set title sprintf("Rotating simple pendulum, design variable L = 1 m ± 3 %% (normal, 99.73 %% inside): where first order breaks down\n{/*0.85 first order is off by more than 10 %% for %.3f < Ω < %.3f rad/s, i.e. within %.1f σ of the critical speed Ω_c = %.4f (σ = %.3f rad/s, from dΩ_c/dL)}", \
    BAD_min, BAD_max, (BAD_max - Oc > Oc - BAD_min ? BAD_max - Oc : Oc - BAD_min)/Sc, Oc, Sc)
set xrange [3.6:4.1]
set xtics 0.05
set mxtics 5
set ylabel "std of ω: first order / exact (quadrature)"
set yrange [0:3]
set ytics 0.5 nomirror
set y2label "share of parts past their own critical speed" tc rgb "#d9730d"
set y2range [0:1.2]
set y2tics 0.2 nomirror tc rgb "#d9730d"
set object 3 rectangle from graph 0, first 0.9 to graph 1, first 1.1 behind fc rgb "#8fd17f" fs transparent solid 0.35 noborder
set label 4 "first order within ±10 %" at graph 0.995, first 1.15 right font ",9" tc rgb "#3a7d2a"
if (Sc == Sc) {
    set object 2 rectangle from first Oc - 2*Sc, graph 0 to first Oc + 2*Sc, graph 1 behind fc rgb "#ececec" fs solid 1.0 noborder
    set label 5 "Ω_c ± 2σ" at first Oc, graph 0.03 center font ",9" tc rgb "#666666"
}
if (R_max_y > 3) { set label 6 sprintf("ratio axis clipped at 3 (first order peaks at %.0f× at Ω = %.4f)", R_max_y, R_pos_max_y) at graph 0.99, graph 0.97 right font ",9" tc rgb "#1f4e9c" front }
set key at graph 0.01, graph 0.97 left top Left reverse font ",10" samplen 2
@mark_critical
plot FINE using "Omega":(ratio(column("std1"), column("quad_std1"))) with lines ls 1 title "std: first order / exact", \
     MCF  using "Omega":(ratio(column("mc_std1"), column("quad_std1"))):(2*ratio(column("mc_se_std1"), column("quad_std1"))) \
          with yerrorbars ls 2 pt 7 ps 0.5 title sprintf("std: Monte Carlo / exact, ±2 s.e. (N = %d)", MC_N), \
     FINE using "Omega":(column("p_crossed1")) axes x1y2 with lines lc rgb "#d9730d" lw 2 title "past Ω_c: first order, Φ(-λ/σ_λ)", \
     MCF  using "Omega":(column("mc_crossed1")) axes x1y2 with points lc rgb "#d9730d" pt 6 ps 0.8 title "past Ω_c: Monte Carlo"
