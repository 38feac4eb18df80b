# Paper Fig. 2: the rotating simple pendulum's equilibrium angle θ* vs the spin speed.
load FIGDIR."/common.gp"
load OUT."/simple_critical.gp"
set output OUT."/fig02_simple_equilibrium.png"
set title "Rotating simple pendulum (uniform bar, m = 3 kg, nominal L = 1 m): equilibrium angle θ* vs spin speed (paper Fig. 2)\n{/*0.85 design variable L; nominal design (the tolerance does not enter). Line: spintol sweep; circles: closed form cos θ* = 3g/(2LΩ^2) above Ω_c}"
set ylabel "equilibrium angle θ* (rad)"
set yrange [-0.05:1.75]
set ytics 0.25
set arrow 1 from graph 0, first pi/2 to graph 1, first pi/2 nohead dt 3 lc rgb "#888888"
set label 1 "π/2" at graph 0.99, first pi/2 right offset 0, 0.6 tc rgb "#666666"
set key left top

@mark_critical
set samples 61
plot OUT."/simple_fo.csv" using "Omega":"q:theta" with lines ls 1 title "θ* (spintol)", \
     theta_cf(x, 1.0) with points pt 6 ps 1 lc rgb "#2ca02c" title "closed form (every 0.1 rad/s)"
