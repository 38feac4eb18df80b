# The paper's rotating simple pendulum: a uniform bar (m = 3 kg, L = 1 m) hinged on a
# vertical shaft that spins at Omega.  Below the critical speed sqrt(3g/2L) = 3.8354 rad/s
# the bar hangs straight down; above it, it swings out to cos(theta) = 3g/(2 L Omega^2).
#   spintol sweep examples/simple_pendulum.yaml --omega 0:6:0.05
name: rotating simple pendulum
gravity: [0, 0, -9.80665]
parameters:
  m: 3        # kg
  L: 1        # m
bodies:
  - name: shaft
    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], speed: Omega}
  - name: bar
    joint: {name: theta, type: revolute, parent: shaft, axis: [0, 1, 0]}
    rod: {mass: m, length: L, direction: [0, 0, -1]}
tolerances:
  L: 3%       # +-3 % of nominal, normal, sigma = T/3
