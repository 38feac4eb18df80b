# Paper Fig. 8: the rotating double pendulum's equilibrium angles vs the spin speed.
load FIGDIR."/common.gp"
load OUT."/double_critical.gp"
set output OUT."/fig08_double_equilibrium.png"
set title "Rotating double pendulum (two bars, 3 kg, nominal L1 = L2 = 1 m): equilibrium angles vs spin speed (paper Fig. 8)\n{/*0.85 design variable L1 (upper bar); nominal design. θ_1 from the shaft, θ_2 of the lower bar relative to the upper one}"
set ylabel "equilibrium angle (rad)"
set yrange [-0.05:1.75]
set ytics 0.25
set arrow 1 from graph 0, first pi/2 to graph 1, first pi/2 nohead dt 3 lc rgb "#888888"
set label 1 "π/2" at graph 0.99, first pi/2 right offset 0, 0.6 tc rgb "#666666"
set key left top

@mark_critical
plot OUT."/double_fo.csv" using "Omega":"q:theta1" with lines ls 1 title "θ_1^*", \
     ''                   using "Omega":"q:theta2" with lines ls 5 title "θ_2^*"
