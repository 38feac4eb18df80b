# Std of ω_J vs Ω: first order (the paper's proposed method) vs Monte Carlo (with its
# ±2 standard-error band) vs the quadrature reference (exact), with a zoom on the
# critical speed and, underneath, each method minus the reference: there Monte
# Carlo's band shows what is noise.  Loaded by fig05, fig11 and fig12 after common.gp
# and the critical speeds, with: OUTPNG, TITLE, DATA (CSV with std<J>, quad_std<J>,
# mc_std<J>, mc_se_std<J>), J, ZOOM (centre of the zoom, rad/s), ZOOM_W (half-width);
# optional: INSET = "x y w h" (screen), KEY_X, KEY_Y, KEY_POS (graph, "right top"...),
# CLIP_X, CLIP_Y, CLIP_POS (where the clipping note goes).
if (!exists("INSET")) INSET = "0.085 0.42 0.4 0.38"
if (!exists("KEY_X")) { KEY_X = 0.99; KEY_Y = 0.62; KEY_POS = "right top" }
if (!exists("CLIP_X")) { CLIP_X = 0.99; CLIP_Y = 0.35; CLIP_POS = "right" }
s_fo = sprintf("std%d", J); s_q = sprintf("quad_std%d", J)
s_mc = sprintf("mc_std%d", J); s_se = sprintf("mc_se_std%d", J)

stats DATA using "Omega":(column(s_q)) name "Q" nooutput
stats DATA using "Omega":(column(s_fo)) name "F" nooutput
stats DATA using "Omega":(column(s_mc)) name "M" nooutput
stats DATA using "Omega":(2*column(s_se)) name "SE" nooutput
stats DATA using "Omega":(column(s_mc) - column(s_q)) name "DM" nooutput
stats DATA using "Omega":((column(s_mc) - column(s_q))/column(s_se)) name "Z" nooutput
# Clip the std axis so that the first-order peak at the critical speed (dω/db → ∞
# there) does not flatten everything else; say so on the plot.
ymax = 1.5*(Q_max_y > M_max_y ? Q_max_y : M_max_y)
ymax = (F_max_y < ymax) ? 1.1*(F_max_y > ymax/1.5 ? F_max_y : ymax/1.5) : ymax

if (strstrt(GPVAL_TERMINALS, "pngcairo") > 0) {
    set terminal pngcairo enhanced size 1000,800 font "Sans,11" linewidth 1.3
} else {
    set terminal png enhanced size 1000,800 font "DejaVuSans,10" linewidth 1.3
}
set output OUTPNG
set multiplot
set lmargin 11; set rmargin 3

# --- main panel
set origin 0, 0.3; set size 1, 0.7
set title TITLE
set bmargin 0.5
set format x ""; set xlabel ""
set ylabel sprintf("std of ω_%d (rad/s)", J)
set yrange [0:ymax]
eval sprintf('set key at graph %g, graph %g %s font ",10"', KEY_X, KEY_Y, KEY_POS)
@mark_critical
if (F_max_y > ymax) {
    set label 2 sprintf("std axis clipped at %.3g rad/s; first order\npeaks at %.3g rad/s at Ω = %.3f on this\n0.01 rad/s grid, and diverges at Ω_c", ymax, F_max_y, F_pos_max_y) \
        at graph CLIP_X, graph CLIP_Y @CLIP_POS font ",9" tc rgb "#1f4e9c" front
}
MAIN = "plot DATA using 'Omega':(column(s_mc) - 2*column(s_se)):(column(s_mc) + 2*column(s_se)) \
             with filledcurves fc rgb MCBAND title 'Monte Carlo ±2 std. errors', \
     ''  using 'Omega':(column(s_mc)) with lines ls 2 title sprintf('Monte Carlo, %d samples', MC_N), \
     ''  using 'Omega':(column(s_fo)) with lines ls 1 title 'first order (proposed)', \
     ''  using 'Omega':(column(s_q)) with lines ls 3 title 'quadrature reference (exact)'"
@MAIN
# the main graph's edges, in screen coordinates (for the inset's background below)
gp_scale = exists("GPVAL_TERM_SCALE") ? GPVAL_TERM_SCALE : 1
main_l = real(GPVAL_TERM_XMIN)*gp_scale/GPVAL_TERM_XSIZE; main_r = real(GPVAL_TERM_XMAX)*gp_scale/GPVAL_TERM_XSIZE
main_b = real(GPVAL_TERM_YMIN)*gp_scale/GPVAL_TERM_YSIZE; main_t = real(GPVAL_TERM_YMAX)*gp_scale/GPVAL_TERM_YSIZE

# --- difference panel: each method minus the exact std
unset title; unset label 2
set origin 0, 0; set size 1, 0.31
set tmargin 0.5; set bmargin 3.2
set format x "% h"
set xlabel "spin speed Ω (rad/s)"
dr = 2.5*SE_max_y
set yrange [-dr:dr]
set ytics auto format "% h" font ",9"
set ylabel "minus exact (rad/s)"
set key at graph 0.01, graph 0.97 left top font ",9" vertical Left reverse samplen 2 nobox
crit_labels = 0
@mark_critical
set label 7 sprintf("Monte Carlo - exact: largest |z| = %.1f standard errors (at Ω = %.2f)", \
    (-Z_min_y > Z_max_y ? -Z_min_y : Z_max_y), (-Z_min_y > Z_max_y ? Z_pos_min_y : Z_pos_max_y)) \
    at graph 0.01, graph 0.08 left font ",9" tc rgb "#b01010" front
plot DATA using "Omega":(column(s_mc) - column(s_q) - 2*column(s_se)):(column(s_mc) - column(s_q) + 2*column(s_se)) \
          with filledcurves fc rgb MCBAND title "Monte Carlo - exact, ±2 s.e.", \
     ''   using "Omega":(column(s_mc) - column(s_q)) with lines ls 2 title "", \
     ''   using "Omega":(column(s_fo) - column(s_q)) with lines ls 1 title "first order - exact (off scale near Ω_c)", \
     0 with lines lc rgb "#111111" lw 1 dt (6,4) notitle
unset label 7

# --- zoom on the critical speed, in the free space at the left of the main panel
unset key; unset label
set lmargin; set rmargin; set tmargin; set bmargin
set ytics auto format "% h"; set yrange [0:ymax]
set format x "% h"
set xlabel sprintf("Ω (rad/s), zoom on %.2f ± %.2f", ZOOM, ZOOM_W) offset 0, 0.5 font ",9"
set ylabel ""
set tics font ",9"
set xrange [ZOOM - ZOOM_W : ZOOM + ZOOM_W]
crit_xmin = ZOOM - ZOOM_W; crit_xmax = ZOOM + ZOOM_W
@mark_critical
set xtics auto; set mxtics default
set origin real(word(INSET, 1)), real(word(INSET, 2))
set size real(word(INSET, 3)), real(word(INSET, 4))
# An opaque background behind the whole inset (its graph, tick labels and x label, all
# inside its origin/size box), kept just inside the main graph so as not to cover the
# main panel's border and tick marks: the main panel's curves, grid and critical-speed
# lines, which pass under the inset, stop at its edge.  In screen coordinates, because
# gnuplot clips an object given in graph coordinates to the graph area, which left the
# inset's tick labels and x label over whatever the main panel drew there.
ins_pad = 0.012
ins_l = real(word(INSET, 1)); ins_b = real(word(INSET, 2))
ins_r = ins_l + real(word(INSET, 3)); ins_t = ins_b + real(word(INSET, 4))
ins_l = (ins_l > main_l + ins_pad) ? ins_l : main_l + ins_pad
ins_r = (ins_r < main_r - ins_pad) ? ins_r : main_r - ins_pad
ins_b = (ins_b > main_b + ins_pad) ? ins_b : main_b + ins_pad
ins_t = (ins_t < main_t - ins_pad) ? ins_t : main_t - ins_pad
set object 1 rectangle from screen ins_l, screen ins_b to screen ins_r, screen ins_t behind \
    fc rgb "white" fillstyle solid 1.0 border lc rgb "#bbbbbb" lw 0.8
@MAIN
unset multiplot
