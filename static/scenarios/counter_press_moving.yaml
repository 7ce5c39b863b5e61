# Counter-press: the ball comes loose in midfield. Robot 3 is the closest (0.75 m) but it has
# just started its forward run to the outlet spot at 3 m/s, away from the ball; robot 2 is
# 1.95 m away, already charging at the ball at 2.5 m/s. Who should press?
#
# The rules (counter_press_rules.yaml) assign by time to reach (cost: time, 3 m/s and 3 m/s²):
# the robot already on its way presses and nobody turns round. Robot 2 presses, robot 3 carries
# on to the outlet, robot 5 marks; the latest arrival is 1.75 s. That is what expect: checks.
#
# With cost: distance (the paper's, and the shipped playbook's) the same rules send the closest
# robot back: robot 3 presses, robot 2 drops to mark, robot 5 runs to the outlet, and the last
# robot arrives after 2.6 s. Change `cost: time` to `cost: distance` in the rules to see it;
# tests/rules/test_motion.py checks both.
rules: counter_press_rules.yaml
name: "Counter-press: who reaches the loose ball first"
field: division_b
referee: normal_start
us:
  color: yellow
  keeper: 0
  robots:
    0: [-4.3, 0]
    1: [-3.0, 0.2]
    2: {pos: [-1.1, 0.9], vel: [2.5, 0]}
    3: {pos: [1.6, 0.9], vel: [1.38, -2.66]}
    4: [-1.9, 1.4]
    5: [1.0, -1.5]
them:
  color: blue
  keeper: 0
  robots:
    0: [4.3, 0]
    1: [2.5, -0.6]
    2: [3.0, 1.8]
    3: [-0.9, -1.3]
    4: [-1.5, 1.7]
    5: [2.2, 0.0]
ball: [1.0, 0.9]
expect:
  situation: loose_ball
  tasks: {ball_handler: 1, defender: 1, marker: 2, supporter: 1}
  roles: {0: keeper, 1: defender, 2: ball_handler, 3: supporter, 4: marker, 5: marker}
