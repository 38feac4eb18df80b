name: articulated rotor blade (flap and lag hinges)
# A hub spinning about the vertical axis carries one blade on an offset flap hinge and
# a lag hinge with a spring.  Gravity makes the blade cone down a little; once coned,
# Coriolis forces couple flap and lag, so Ĉ is not zero (the sweep's `gyro` column).
parameters:
  e: 0.3          # hinge offset from the shaft, m
  R: 4            # blade length, m
  mb: 25          # blade mass, kg
  klag: 2.0e4     # lag spring, N m/rad
bodies:
  - name: hub
    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], speed: Omega}
    inertia: {mass: 40, com: [0, 0, 0], I: [2, 2, 3.5, 0, 0, 0]}
  - name: cuff
    joint: {name: flap, type: revolute, parent: hub, at: [e, 0, 0], axis: [0, -1, 0]}
    point: {mass: 1, at: [0.05, 0, 0]}
  - name: blade
    joint: {name: lag, type: revolute, parent: cuff, at: [0.1, 0, 0], axis: [0, 0, 1], stiffness: klag}
    rod: {mass: mb, length: R, direction: [1, 0, 0]}
tolerances:
  e: 2%
  mb: 1%
