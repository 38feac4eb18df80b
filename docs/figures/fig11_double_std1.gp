# Paper Fig. 11: std of the double pendulum's first natural frequency, T = 3 %.
load FIGDIR."/common.gp"
load OUT."/double_critical.gp"
OUTPNG = OUT."/fig11_double_std1.png"
TITLE = "Rotating double pendulum: std of the first natural frequency ω_1 vs spin speed (paper Fig. 11)\n{/*0.85 design variable L1 = 1 m ± 3 % (normal, 99.73 % inside), L2 = 1 m exact}"
DATA = OUT."/double_mc_quad.csv"; J = 1
@find_instability
ZOOM = (Oc == Oc) ? Oc : 2.6797
ZOOM_W = 0.2
load FIGDIR."/std_compare.gp"
