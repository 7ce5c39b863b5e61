# Issue 8: a velocity of 1e308 m/s (coordinates and speeds beyond 1 km are refused).
field: division_b
referee: normal_start
us: {color: yellow, robots: {0: {pos: [-4, 0], vel: [1.0e+308, 0]}}}
them: {color: blue, robots: {0: [4, 0]}}
ball: [0, 0]
