bodies:
  - name: shaft
    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], speed: Omega}
  - name: a
    joint: {name: ja, parent: shaft, axis: [0, 1, 0]}
    point: {mass: 1, at: [0, 0, -1]}
  - name: b
    joint: {name: jb, parent: [shaft, a], axis: [0, 1, 0]}
    point: {mass: 1, at: [0, 0, -1]}
