# Paper Fig. 5: std of the simple pendulum's natural frequency, T = 3 %.
load FIGDIR."/common.gp"
load OUT."/simple_critical.gp"
OUTPNG = OUT."/fig05_simple_std.png"
TITLE = "Rotating simple pendulum: std of the natural frequency ω vs spin speed (paper Fig. 5)\n{/*0.85 design variable L = 1 m ± 3 % (normal, 99.73 % inside). The paper's analytical solution: the quadrature reference (exact even across Ω_c)}"
DATA = OUT."/simple_mc_quad.csv"; J = 1
@find_instability
ZOOM = (Oc == Oc) ? Oc : Wc(1.0); ZOOM_W = 0.25
load FIGDIR."/std_compare.gp"
