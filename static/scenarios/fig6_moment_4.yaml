# Fig. 6 of the STOx 2018 ETDP, moment 4 of 6: We carry it to the centre: the marker becomes an attacker.
name: "Fig. 6 moment 4"
field: division_b
referee: normal_start
us:
  color: yellow
  keeper: 0
  robots:
    0: [-4.3, 0.05]
    1: [-0.15, 0.45]
    2: [0.9, -1.1]
    3: [2, -0.3]
    4: [-2.6, 0.4]
    5: [-3.2, 0.2]
them:
  color: blue
  keeper: 0
  robots:
    0: [4.3, 0]
    1: [-0.8, 0.9]
    2: [-1.6, -0.3]
    3: [-1.2, 1.5]
    4: [0.8, -0.6]
    5: [1.5, 0.3]
ball: [0, 0.5]
expect:
  situation: attack
  tasks: {attacker: 1, ball_handler: 1, defender: 2, supporter: 1}
  roles: {0: keeper, 1: ball_handler, 2: supporter, 3: attacker, 4: defender, 5: defender}
