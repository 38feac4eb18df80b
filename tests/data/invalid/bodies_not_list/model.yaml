name: x
bodies:
  shaft: {}
