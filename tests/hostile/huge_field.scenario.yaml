# Issue 8: a field of 1e308 m made every distance overflow.
field: {length: 1.0e+308, width: 1.0e+308}
referee: normal_start
us: {color: yellow, keeper: 0, robots: {0: [-4, 0], 1: [1.0e+307, 1.0e+307]}}
them: {color: blue, robots: {0: [4, 0]}}
ball: [1.7e+307, 1.7e+307]
