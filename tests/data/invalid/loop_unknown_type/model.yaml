parameters: {m: 1, M: 4, l: 0.3}
bodies:
  - name: spindle
    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], speed: Omega}
  - name: arm1
    joint: {name: a1, type: revolute, parent: spindle, axis: [0, -1, 0], initial: 0.9}
    point: {mass: m, at: [0, 0, -l]}
  - name: sleeve
    joint: {name: s, type: prismatic, parent: spindle, axis: [0, 0, -1], initial: 0.37}
    point: {mass: M}
  - name: link1
    joint: {name: b1, type: revolute, parent: sleeve, axis: [0, 1, 0], initial: 0.9}
loops:
  - {name: ball1, type: spherical, body: link1, at: [0, 0, l], to: arm1, to_at: [0, 0, -l]}
