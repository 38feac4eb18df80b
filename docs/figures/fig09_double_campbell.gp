# Paper Fig. 9: the rotating double pendulum's Campbell diagram.
load FIGDIR."/common.gp"
load OUT."/double_critical.gp"
set output OUT."/fig09_double_campbell.png"
set title "Rotating double pendulum (nominal L1 = L2 = 1 m): natural frequencies vs spin speed, Campbell diagram (paper Fig. 9)\n{/*0.85 design variable L1; nominal design. Resonance where ω_1 = Ω (dotted red line); ω_1 = 0 where the chain leaves the axis}"
set ylabel "natural frequency ω (rad/s)"
set yrange [0:*]
set key left top

@mark_critical
plot OUT."/double_fo.csv" using "Omega":"freq1" with lines ls 1 title "ω_1", \
     ''                   using "Omega":"freq2" with lines ls 5 title "ω_2", \
     x with lines lc rgb "red" lw 2 dt 3 title "ω = Ω (engine order 1)"
