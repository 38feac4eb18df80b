name: bad_inertia
parameters:
  m: 3
  L: 1
bodies:
  - name: shaft
    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], speed: Omega}
  - name: bar
    joint: {name: theta, type: revolute, parent: shaft, axis: [0, 1, 0]}
    inertia: {mass: m, com: [0, 0, -0.5], I: [1, 1, 3]}
tolerances:
  L: 3%
