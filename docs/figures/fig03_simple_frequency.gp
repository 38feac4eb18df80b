# Paper Fig. 3: the rotating simple pendulum's natural frequency vs the spin speed.
load FIGDIR."/common.gp"
load OUT."/simple_critical.gp"
set output OUT."/fig03_simple_frequency.png"
set title "Rotating simple pendulum (m = 3 kg, nominal L = 1 m): natural frequency ω vs spin speed (paper Fig. 3)\n{/*0.85 design variable L; nominal design. Line: spintol sweep; circles: closed form ω^2 = 3g/(2L) - Ω^2 below Ω_c, ω = Ω sin θ* above}"
set ylabel "natural frequency ω (rad/s)"
set yrange [0:*]
set key left top

@mark_critical
set samples 61
plot OUT."/simple_fo.csv" using "Omega":"freq1" with lines ls 1 title "ω (spintol)", \
     omega_cf(x, 1.0) with points pt 6 ps 1 lc rgb "#2ca02c" title "closed form (every 0.1 rad/s)", \
     x with lines lc rgb "red" lw 1.5 dt 3 title "ω = Ω"
