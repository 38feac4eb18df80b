gravity: [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]]
bodies:
  - name: shaft
    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}
  - name: bar
    joint: {name: theta, parent: shaft, axis: [0, 1, 0]}
    rod: {mass: 3, length: 1, direction: [0, 0, -1]}
