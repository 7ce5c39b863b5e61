# Fig. 6 of the STOx 2018 ETDP, moment 6 of 6: In their third: ball handler, two support attackers, two defenders stay back.
name: "Fig. 6 moment 6"
field: division_b
referee: normal_start
us:
  color: yellow
  keeper: 0
  robots:
    0: [-4.3, 0]
    1: [2.45, 0.6]
    2: [2.7, -1.3]
    3: [2.1, 1.9]
    4: [-3, 0.2]
    5: [-2.6, -0.4]
them:
  color: blue
  keeper: 0
  robots:
    0: [4.3, 0.1]
    1: [2.9, 0.3]
    2: [1.3, 0.2]
    3: [3, 1]
    4: [2, -1.2]
    5: [3.2, -0.5]
ball: [2.6, 0.6]
expect:
  situation: attack
  tasks: {ball_handler: 1, defender: 2, supporter: 2}
  roles: {0: keeper, 1: ball_handler, 2: supporter, 3: supporter, 4: defender, 5: defender}
