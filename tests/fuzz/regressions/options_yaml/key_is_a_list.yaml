? [planes, seed]
: 1
planes:
  ? {a: 1}
  : 2
