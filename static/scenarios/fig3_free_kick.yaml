# Fig. 3 of the STOx 2018 ETDP: a free kick for yellow, analysed by both teams.
# Yellow (us) attacks: ball handler, a supporter and an attacker, a distractor (and a defender).
# Blue (them) defends: the ball handler as a wall, two markers (and a clearer, a defender).
name: "Fig. 3 free kick"
field: division_b
referee: direct_free_us
us:
  color: yellow
  keeper: 0
  robots:
    0: [-4.3, 0]
    1: [1, -0.85]
    2: [1.9, 1.1]
    3: [2.7, 0.9]
    4: [-2.9, -0.2]
    5: [2.6, -1.6]
them:
  color: blue
  keeper: 0
  robots:
    0: [4.3, 0]
    1: [1.9, -0.5]
    2: [2.6, -0.3]
    3: [2.2, 0.8]
    4: [1.8, -1.4]
    5: [2.9, 0.4]
ball: [1.2, -0.8]
expect:
  - situation: attack_free_kick
    tasks: {attacker: 1, ball_handler: 1, defender: 1, distractor: 1, supporter: 1}
    roles: {0: keeper, 1: ball_handler, 2: attacker, 3: supporter, 4: defender, 5: distractor}
  - team: them
    situation: defend_free_kick
    tasks: {ball_handler: 1, clearer: 1, defender: 1, marker: 2}
    roles: {0: keeper, 1: ball_handler, 2: clearer, 3: marker, 4: marker, 5: defender}
