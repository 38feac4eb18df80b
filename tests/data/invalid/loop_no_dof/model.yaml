parameters: {m: 3, L: 1}
bodies:
  - name: shaft
    joint: {name: spin, parent: ground, axis: [0, 0, 1], speed: Omega}
  - name: bar
    joint: {name: theta, parent: shaft, axis: [0, 1, 0], initial: 0.2}
    rod: {mass: m, length: L, direction: [0, 0, -1]}
# the bar's tip held at a point of the shaft: nothing can move
loops:
  - {name: tie, type: ball, body: bar, at: [0, 0, -L], to: shaft, to_at: [-L*sin(0.2), 0, -L*cos(0.2)]}
