name: articulated rotor blade with a lag damper
# The rotor blade of rotor_blade.yaml (a hub spinning about the vertical axis, a blade on
# an offset flap hinge and a lag hinge with a spring) with a damper on the lag hinge, as
# helicopter rotors have against ground resonance.  The damper enters C^ (its symmetric
# part, beside the Coriolis coupling of flap and lag): on the full problem (`--problem
# full`, the default) the lag mode has a damping ratio zeta of about 10 % and a damped
# frequency a little below the undamped one, the flap mode a small zeta through its
# coupling to lag; the undamped problem (`--problem undamped`) cannot see the damper.
# The damper's tolerance moves zeta (the dzeta<j>/dclag columns), barely the frequencies.
#   spintol sweep examples/rotor_blade_damped.yaml --omega 4:40:4
#   spintol modes examples/rotor_blade_damped.yaml --omega 30
parameters:
  e: 0.3          # hinge offset from the shaft, m
  R: 4            # blade length, m
  mb: 25          # blade mass, kg
  klag: 2.0e4     # lag spring, N m/rad
  clag: 450       # lag damper, N m s/rad
bodies:
  - name: hub
    joint: {name: spin, type: revolute, parent: ground, axis: [0, 0, 1], speed: Omega}
    inertia: {mass: 40, com: [0, 0, 0], I: [2, 2, 3.5, 0, 0, 0]}
  - name: cuff
    joint: {name: flap, type: revolute, parent: hub, at: [e, 0, 0], axis: [0, -1, 0]}
    point: {mass: 1, at: [0.05, 0, 0]}
  - name: blade
    joint: {name: lag, type: revolute, parent: cuff, at: [0.1, 0, 0], axis: [0, 0, 1],
            stiffness: klag, damping: clag}
    rod: {mass: mb, length: R, direction: [1, 0, 0]}
tolerances:
  e: 2%
  mb: 1%
  clag: 10%
