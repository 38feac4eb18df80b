name: gyroscopic rotor (a disk on a two-hinge gimbal)
description: >
  The Campbell diagram of `make figures` (docs/figures/make-figures.sh).  A disk of
  polar inertia Ip and diametral inertia Id spins at Omega in a housing carried by two
  hinges at right angles (a gimbal) with torsion springs k, without gravity.  The hinges
  do not turn with the disk, so the coordinates are inertial: the disk whirls at
  Id w^2 -+ Ip Omega w - k = 0, forward and backward whirl starting together at
  sqrt(k/Id) = 100 rad/s at rest (a repeated pair) and splitting as +-Ip/(2 Id) Omega.
  The numbers of the acceptance check shared/checks/05-gyroscopic-disk.sh.
gravity: [0, 0, 0]
parameters:
  k: 500          # hinge springs, N m/rad
  Id: 0.05        # diametral moment of inertia of the disk, kg m^2
  Ip: 0.08        # polar moment of inertia, kg m^2
bodies:
  - name: gimbal
    joint: {name: tx, parent: ground, axis: [1, 0, 0], stiffness: k}
  - name: housing
    joint: {name: ty, parent: gimbal, axis: [0, 1, 0], stiffness: k}
  - name: disk
    joint: {name: spin, parent: housing, axis: [0, 0, 1], speed: Omega}
    inertia: {mass: 3, com: [0, 0, 0], I: [Id, Id, Ip, 0, 0, 0]}
tolerances:
  k: 10%          # spring rate
  Id: 3%
  Ip: 3%
