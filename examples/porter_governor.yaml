name: Porter governor (closed loops)
# A spindle spinning about the vertical axis carries two arms of length l hinged on the
# axis, each with a ball m at its end, and a sleeve M that slides on the spindle, hung
# from the balls by two links of length l.  Each side is a closed loop: the tree is cut
# where a link meets its ball (a `ball` loop: the two points coincide).  The loops are
# planar in 3-D (each gives 3 equations of rank 2): 5 joints, rank 4, 1 degree of
# freedom.  Above Omega_c = sqrt((m + M) g / (m l)) = 12.78 rad/s the arms open to
#   cos(alpha) = (m + M) g / (m Omega^2 l),   s = 2 l cos(alpha) (the sleeve's travel),
#   w^2 = m Omega^2 sin(alpha)^2 / (m + 2 M sin(alpha)^2)
# (DESIGN section 9).  Below it the arms fold onto the spindle, where the two loops'
# equations lose rank (a singular configuration: status, not a frequency).
#   spintol check examples/porter_governor.yaml
#   spintol sweep examples/porter_governor.yaml --omega 14:40:2
parameters:
  m: 1        # each ball, kg
  M: 4        # the sleeve, kg
  l: 0.3      # arms and links, m
bodies:
  - name: spindle
    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], speed: Omega}
  - name: arm1
    joint: {name: a1, type: revolute, parent: spindle, axis: [0, -1, 0], initial: 0.9}
    point: {mass: m, at: [0, 0, -l]}
  - name: arm2
    joint: {name: a2, type: revolute, parent: spindle, axis: [0, 1, 0], initial: 0.9}
    point: {mass: m, at: [0, 0, -l]}
  - name: sleeve
    joint: {name: s, type: prismatic, parent: spindle, axis: [0, 0, -1], initial: 0.37}
    point: {mass: M}
  - name: link1                   # massless links, hinged on the sleeve
    joint: {name: b1, type: revolute, parent: sleeve, axis: [0, 1, 0], initial: 0.9}
  - name: link2
    joint: {name: b2, type: revolute, parent: sleeve, axis: [0, -1, 0], initial: 0.9}
loops:
  - {name: ball1, type: ball, body: link1, at: [0, 0, l], to: arm1, to_at: [0, 0, -l]}
  - {name: ball2, type: ball, body: link2, at: [0, 0, l], to: arm2, to_at: [0, 0, -l]}
tolerances:
  l: 1%       # the links' and arms' length (a loop's geometry), normal
  M: 2%
