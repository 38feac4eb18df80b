# A gyroscopic rotor: a disk (polar inertia Ip about its spin axis, diametral Id) in a
# housing on a two-hinge gimbal whose torsion springs k hold it to the ground (the
# bearings' stiffness), spinning at Omega.  The springs stay in space and the disk turns
# in them (the spin joint is the leaf), so the free coordinates, the two tilts, are
# inertial.
#
# What it shows (the full problem, `--problem full`, the default): at rest the two
# tilt modes are one repeated frequency sqrt(k/Id) = 100 rad/s; spinning, the
# gyroscopic coupling Ip Omega splits them into a backward and a forward whirl,
#   Id w^2 -+ Ip Omega w - k = 0:   w = (sqrt(Ip^2 Omega^2 + 4 Id k) -+ Ip Omega) / (2 Id),
# which fall and rise with speed (the Campbell diagram).  The backward whirl meets the
# line w = Omega (`critical --order 1`) at Omega = sqrt(k/(Id + Ip)) = 62.017 rad/s; the
# forward one never does, as Ip > Id (a disk, not a drum).  The undamped problem
# (`--problem undamped`) ignores C^ and says 100 rad/s at every speed: wrong by 40 %
# at 100 rad/s.
#   spintol sweep examples/gyroscopic_rotor.yaml --omega 0:150:5
#   spintol critical examples/gyroscopic_rotor.yaml --omega 0:150 --order 1
#   spintol modes examples/gyroscopic_rotor.yaml --omega 50
name: gyroscopic rotor on a gimbal
gravity: [0, 0, 0]     # the disk's centre is on both hinge axes: weight would not matter
parameters:
  k: 500               # gimbal (bearing) springs, N m/rad, each hinge
  Id: 0.05             # diametral moment of inertia of the disk, kg m^2
  Ip: 0.08             # polar moment of inertia, kg m^2
bodies:
  - name: gimbal
    joint: {name: tx, type: revolute, parent: ground, axis: [1, 0, 0], stiffness: k}
  - name: housing
    joint: {name: ty, type: revolute, parent: gimbal, axis: [0, 1, 0], stiffness: k}
  - name: disk
    joint: {name: spin, type: revolute, parent: housing, axis: [0, 0, 1], speed: Omega}
    inertia: {mass: 3, com: [0, 0, 0], I: [Id, Id, Ip]}
tolerances:
  k: 3%                # the springs
  Ip: 2%               # the disk's polar inertia: moves the whirl split, not the rest value
