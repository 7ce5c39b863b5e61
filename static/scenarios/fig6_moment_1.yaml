# Fig. 6 of the STOx 2018 ETDP, moment 1 of 6: Their free kick in our half: wall, two markers on the pass lanes, clearer, defender.
name: "Fig. 6 moment 1"
field: division_b
referee: direct_free_them
us:
  color: yellow
  keeper: 0
  robots:
    0: [-4.3, 0]
    1: [-2.05, 0.95]
    2: [-2.35, -0.3]
    3: [-2, 1.55]
    4: [-2.9, 0.6]
    5: [-3.4, 0.4]
them:
  color: blue
  keeper: 0
  robots:
    0: [4.3, 0]
    1: [-1.3, 1.35]
    2: [-2.5, -0.5]
    3: [-2.2, 1.8]
    4: [0.5, -1]
    5: [1.5, 0.5]
ball: [-1.5, 1.2]
expect:
  situation: defend_free_kick
  tasks: {ball_handler: 1, clearer: 1, defender: 1, marker: 2}
  roles: {0: keeper, 1: ball_handler, 2: marker, 3: marker, 4: clearer, 5: defender}
