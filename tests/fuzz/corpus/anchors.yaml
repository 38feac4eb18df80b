parameters: {m: 3, L: 1}
bodies:
  - name: shaft
    joint: &j {name: spin, parent: ground, axis: &z [0, 0, 1], speed: Omega}
  - name: bar
    joint: {name: theta, parent: shaft, axis: [0, 1, 0]}
    rod: &r {mass: m, length: L, direction: [0, 0, -1]}
    mass: [{rod: *r}, {rod: *r}]
