name: nothing
parameters:
  m: 1
