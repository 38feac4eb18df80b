parameters: {m: 3, L: 1}
bodies:
  - name: shaft
    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}
  - name: bar
    joint: {name: theta, parent: shaft, axis: [0, 1, 0]}
    rod: {mass: m, length: L, direction: [0, 0, -1]}
tolerances: {L: 3%}
correlation:
  - [L, m, 0.5]
