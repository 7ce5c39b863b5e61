# Fig. 6 of the STOx 2018 ETDP, moment 2 of 6: They pass to 3, who dribbles at our goal: press, clear, mark, two defenders.
name: "Fig. 6 moment 2"
field: division_b
referee: normal_start
us:
  color: yellow
  keeper: 0
  robots:
    0: [-4.3, 0.1]
    1: [-2.2, 1.1]
    2: [-2.45, -0.25]
    3: [-2.65, 1.45]
    4: [-3, 0.7]
    5: [-3.4, 0.15]
them:
  color: blue
  keeper: 0
  robots:
    0: [4.3, 0]
    1: [-1.4, 0.9]
    2: [-2.6, -0.45]
    3: [-2.35, 1.8]
    4: [0.2, -0.8]
    5: [1.2, 0.3]
ball: [-2.45, 1.7]
expect:
  situation: defend_own_half
  tasks: {ball_handler: 1, clearer: 1, defender: 2, marker: 1}
  roles: {0: keeper, 1: ball_handler, 2: marker, 3: defender, 4: clearer, 5: defender}
