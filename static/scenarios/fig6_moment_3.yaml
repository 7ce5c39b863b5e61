# Fig. 6 of the STOx 2018 ETDP, moment 3 of 6: We win the ball deep in our half: the back line stays, one supporter, one marker.
name: "Fig. 6 moment 3"
field: division_b
referee: normal_start
us:
  color: yellow
  keeper: 0
  robots:
    0: [-4.3, 0.1]
    1: [-2.2, 0.75]
    2: [-2.3, -0.3]
    3: [-2.6, 1.3]
    4: [-2.9, 0.6]
    5: [-3.4, 0.3]
them:
  color: blue
  keeper: 0
  robots:
    0: [4.3, 0]
    1: [-1.5, 0.7]
    2: [-2.6, -0.4]
    3: [-2.3, 1.6]
    4: [0, -0.7]
    5: [1, 0.2]
ball: [-2.1, 0.8]
expect:
  situation: attack
  tasks: {ball_handler: 1, defender: 2, marker: 1, supporter: 1}
  roles: {0: keeper, 1: ball_handler, 2: supporter, 3: defender, 4: marker, 5: defender}
