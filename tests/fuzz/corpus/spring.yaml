gravity: [0, 0, -g]
parameters: {g: 9.80665, k: 40, m: 2}
bodies:
  - name: base
    joint: {type: fixed, parent: ground, at: [0, 0, 1]}
  - name: slider
    joint: {type: prismatic, parent: base, axis: [0, 0, 1], stiffness: k, rest: 0.1,
            damping: 0.5, force: 0, initial: -0.2}
    point: {mass: m}
    inertia: {mass: m, com: [0, 0, 0.1], I: [1, 1, 1.5, 0.1, 0, 0]}
    mass:
      - rod: {mass: m/2, length: 1, direction: [1, 0, 0], at: [0, 0, 0]}
  - name: arm
    joint:
      name: swing
      parent: slider
      rotation: {axis: [1, 0, 0], angle: -pi/2}
      axis: [0, 0, 1]
tolerances:
  k: {tol: 5%, dist: uniform}
  m: 0.01
