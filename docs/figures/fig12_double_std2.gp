# Paper Fig. 12: std of the double pendulum's second natural frequency, T = 3 %.
load FIGDIR."/common.gp"
load OUT."/double_critical.gp"
OUTPNG = OUT."/fig12_double_std2.png"
TITLE = "Rotating double pendulum: std of the second natural frequency ω_2 vs spin speed (paper Fig. 12)\n{/*0.85 design variable L1 = 1 m ± 3 % (normal, 99.73 % inside), L2 = 1 m exact}"
DATA = OUT."/double_mc_quad.csv"; J = 2
@find_instability
ZOOM = (Oc == Oc) ? Oc : 2.6797
ZOOM_W = 0.2
INSET = "0.56 0.33 0.4 0.25"; KEY_X = 0.01; KEY_Y = 0.97; KEY_POS = "left top Left reverse"
load FIGDIR."/std_compare.gp"
