# The Porter governor (examples/porter_governor.yaml, closed loops): the sleeve's travel
# and the natural frequency against the spin speed with the closed forms of DESIGN §9,
# and below the frequency's first-order scatter from the model's tolerances.
load FIGDIR."/common.gp"
if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
    set terminal pngcairo enhanced size 1000,780 font "Sans,11" linewidth 1.3
} else {
    set terminal png enhanced size 1000,780 font "DejaVuSans,10" linewidth 1.3
}
set output OUT."/governor.png"
g = 9.80665; m = 1.0; M = 4.0; l = 0.3
c(W) = (m + M) * g / (m * W * W * l)
s_cf(W) = 2 * l * c(W)
w_cf(W) = sqrt(m * W**2 * (1 - c(W)**2) / (m + 2 * M * (1 - c(W)**2)))
set xrange [13:60]
set xtics 5
set mxtics 5
set multiplot title "Porter governor (balls m = 1 kg, sleeve M = 4 kg, arms and links l = 0.3 m; two closed loops)\n{/*0.85 above Ω_c = √((m + M) g / (m l)) = 12.78 rad/s; lines: spintol sweep; symbols: closed forms (DESIGN §9)}"
set lmargin at screen 0.09
set rmargin at screen 0.89
set tmargin at screen 0.88
set bmargin at screen 0.40
unset xlabel
set format x ""
set ylabel "natural frequency ω (rad/s)"
set y2label "sleeve travel s (m)"
set yrange [0:*]
set y2range [0:0.62]
set ytics nomirror
set y2tics
set key at graph 0.98, 0.47 right top
set samples 48
plot OUT."/governor.csv" using "Omega":"freq1" with lines ls 1 title "ω", \
     w_cf(x) with points pt 6 ps 1 lc rgb "#2ca02c" title "ω² = mΩ² sin²α* / (m + 2M sin²α*)", \
     OUT."/governor.csv" using "Omega":"q:s" axes x1y2 with lines ls 5 title "sleeve travel s (right axis)", \
     s_cf(x) axes x1y2 with points pt 4 ps 0.9 lc rgb "#ff7f0e" title "s = 2l cos α*, cos α* = (m + M)g / (mΩ²l)"
set tmargin at screen 0.34
set bmargin at screen 0.08
set xlabel "spin speed Ω (rad/s)"
set format x "%g"
unset y2label
unset y2tics
set ytics mirror
set ylabel "σ_ω (rad/s)"
set yrange [0:0.1]
set ytics 0.02
set key at graph 0.98, 0.95 right top
plot OUT."/governor.csv" using "Omega":"std1" with lines ls 1 title "first-order σ_ω, tolerances l ±1 %, M ±2 % (normal)"
unset multiplot
