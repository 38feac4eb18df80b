name: correlation_not_psd
parameters:
  m: 3
  L: 1
  a: 2
bodies:
  - name: shaft
    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], speed: Omega}
  - name: bar
    joint: {name: theta, type: revolute, parent: shaft, axis: [0, 1, 0]}
    rod: {mass: m, length: L, direction: [0, 0, -1]}
tolerances:
  L: 3%
  m: 1%
  a: 1%
correlation:
  - [L, m, 0.9]
  - [m, a, 0.9]
  - [L, a, -0.9]
