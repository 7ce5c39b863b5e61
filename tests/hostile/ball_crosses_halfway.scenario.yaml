# A sequence for the rank fixtures: the ball crosses the halfway line and back.
field: division_b
referee: normal_start
us: {color: yellow, keeper: 0, robots: {0: [-4.2, 0], 1: [-2, 1], 2: [-2, -1], 3: [-1, 0]}}
them: {color: blue, keeper: 0, robots: {0: [4.2, 0], 1: [1, 1], 2: [1, -1]}}
ball: [1, 0.5]
frames:
  - t: 0
  - {t: 1, ball: [-1, 0.5]}
  - {t: 2, ball: [1, -0.5]}
  - {t: 3, ball: [-1, -0.5]}
