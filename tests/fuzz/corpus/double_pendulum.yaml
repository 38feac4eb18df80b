# The paper's rotating double pendulum: two uniform bars (3 kg, 1 m each) in a chain on a
# vertical shaft that spins at Omega.  The chain leaves the axis at 2.6797 rad/s; the
# first natural frequency equals the speed (resonance) at 1.8948 rad/s.
#   spintol sweep examples/double_pendulum.yaml --omega 0:6:0.05
name: rotating double pendulum
gravity: [0, 0, -9.80665]          # m/s^2; this is the default
parameters:                        # named values; any one can be a design variable
  m: 3
  L1: 1
  L2: 1
bodies:
  - name: shaft
    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], speed: Omega}
  - name: bar1
    joint: {name: theta1, type: revolute, parent: shaft, axis: [0, 1, 0]}
    rod: {mass: m, length: L1, direction: [0, 0, -1]}
  - name: bar2
    joint: {name: theta2, type: revolute, parent: bar1, at: [0, 0, -L1], axis: [0, 1, 0]}
    rod: {mass: m, length: L2, direction: [0, 0, -1]}
tolerances:
  L1: 3%                           # ±3 % of nominal, 99.73 % of parts inside: normal, sigma = T/3
  L2: {tol: 0.03, dist: uniform}   # absolute ±0.03, uniform: sigma = T/sqrt(3)
