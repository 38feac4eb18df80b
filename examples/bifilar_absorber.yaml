name: bifilar centrifugal pendulum absorber (closed loop)
# A hub spinning at Omega carries a counterweight on two parallel links of length l,
# hinged on the hub at radius R, 2d apart: a parallelogram, so the counterweight
# translates on a circle of radius l without turning.  Its frequency is then
#   w = Omega sqrt(R / l)
# whatever its inertia: R/l = 4 tunes it to engine order 2.  The same counterweight hung
# on one pin turns as it swings, and its inertia lowers the order (a different, pendulum
# answer).  The tree is cut where the counterweight meets the second link: a `hinge`
# loop (points coincide, axes stay parallel), 5 equations of rank 2 in the plane.
#   spintol sweep examples/bifilar_absorber.yaml --omega 50:300:50
#   spintol critical examples/bifilar_absorber.yaml --omega 50:300 --order 2
parameters:
  R: 0.2      # pivot radius, m
  l: 0.05     # link length, m
  d: 0.04     # half the pivot spacing, m
  mw: 0.5     # counterweight, kg
  Jw: 2e-4    # its inertia about its centre of mass, kg m^2
bodies:
  - name: hub
    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], speed: Omega}
  - name: link1
    joint: {name: p1, type: revolute, parent: hub, at: [R, d, 0], axis: [0, 0, 1], initial: 0.1}
  - name: weight
    joint: {name: w, type: revolute, parent: link1, at: [l, 0, 0], axis: [0, 0, 1], initial: -0.1}
    inertia: {mass: mw, com: [0, -d, 0], I: [Jw, Jw, Jw]}
  - name: link2
    joint: {name: p2, type: revolute, parent: hub, at: [R, -d, 0], axis: [0, 0, 1], initial: 0.12}
loops:
  - {name: pin2, type: hinge, body: weight, at: [0, -2*d, 0], axis: [0, 0, 1],
     to: link2, to_at: [l, 0, 0], to_axis: [0, 0, 1]}
tolerances:
  l: 0.5%
  R: 0.5%
