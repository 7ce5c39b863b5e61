# Fig. 6 of the STOx 2018 ETDP as one play: the six moments as keyframes (seconds).
# The app plays it back (interpolating between keyframes); rolecall check runs the keyframes
# in order through one planner, so hysteresis carries over from frame to frame.
# The keyframes are set so that rolecall check agrees with the app's playback: keyframes only
# or stepped through the interpolated worlds (--step 0.1, 1/30 or 1/60 s) give the same roles.
# At frame 2 their robot 3 has the ball by more than the possession margin (0.1 m), and robots
# 4 and 5 keep clearer and defender from frame 1 whichever way the play got there.
name: "Fig. 6 play"
field: division_b
frames:
  - t: 0.0
    note: "Their free kick in our half: wall, two markers on the pass lanes, clearer, defender."
    referee: direct_free_them
    ball: [-1.5, 1.2]
    us: {color: yellow, keeper: 0, robots: {0: [-4.3, 0], 1: [-2.05, 0.95], 2: [-2.35, -0.3], 3: [-2, 1.55], 4: [-2.9, 0.6], 5: [-3.4, 0.4]}}
    them: {color: blue, keeper: 0, robots: {0: [4.3, 0], 1: [-1.3, 1.35], 2: [-2.5, -0.5], 3: [-2.2, 1.8], 4: [0.5, -1], 5: [1.5, 0.5]}}
    expect: {situation: defend_free_kick, tasks: {ball_handler: 1, clearer: 1, defender: 1, marker: 2}, roles: {0: keeper, 1: ball_handler, 2: marker, 3: marker, 4: clearer, 5: defender}}
  - t: 1.5
    note: "They pass to 3, who dribbles at our goal: press, clear, mark, two defenders."
    referee: normal_start
    ball: [-2.45, 1.7]
    us: {robots: {0: [-4.3, 0.1], 1: [-2.2, 1.1], 2: [-2.45, -0.25], 3: [-2.65, 1.45], 4: [-3, 0.7], 5: [-3.4, 0.15]}}
    them: {robots: {0: [4.3, 0], 1: [-1.4, 0.9], 2: [-2.6, -0.45], 3: [-2.35, 1.8], 4: [0.2, -0.8], 5: [1.2, 0.3]}}
    expect: {situation: defend_own_half, tasks: {ball_handler: 1, clearer: 1, defender: 2, marker: 1}, roles: {0: keeper, 1: ball_handler, 2: marker, 3: defender, 4: clearer, 5: defender}}
  - t: 3.0
    note: "We win the ball deep in our half: the back line stays, one supporter, one marker."
    referee: normal_start
    ball: [-2.1, 0.8]
    us: {robots: {0: [-4.3, 0.1], 1: [-2.2, 0.75], 2: [-2.3, -0.3], 3: [-2.6, 1.3], 4: [-2.9, 0.6], 5: [-3.4, 0.3]}}
    them: {robots: {0: [4.3, 0], 1: [-1.5, 0.7], 2: [-2.6, -0.4], 3: [-2.3, 1.6], 4: [0, -0.7], 5: [1, 0.2]}}
    expect: {situation: attack, tasks: {ball_handler: 1, defender: 2, marker: 1, supporter: 1}, roles: {0: keeper, 1: ball_handler, 2: supporter, 3: defender, 4: marker, 5: defender}}
  - t: 4.5
    note: "We carry it to the centre: the marker becomes an attacker."
    referee: normal_start
    ball: [0, 0.5]
    us: {robots: {0: [-4.3, 0.05], 1: [-0.15, 0.45], 2: [0.9, -1.1], 3: [2, -0.3], 4: [-2.6, 0.4], 5: [-3.2, 0.2]}}
    them: {robots: {0: [4.3, 0], 1: [-0.8, 0.9], 2: [-1.6, -0.3], 3: [-1.2, 1.5], 4: [0.8, -0.6], 5: [1.5, 0.3]}}
    expect: {situation: attack, tasks: {attacker: 1, ball_handler: 1, defender: 2, supporter: 1}, roles: {0: keeper, 1: ball_handler, 2: supporter, 3: attacker, 4: defender, 5: defender}}
  - t: 6.0
    note: "Fouled in their half: our free kick, with a distractor (the paper's Fig. 3 for yellow)."
    referee: direct_free_us
    ball: [1.2, -0.8]
    us: {robots: {0: [-4.3, 0], 1: [1, -0.85], 2: [1.9, 1.1], 3: [2.7, 0.9], 4: [-2.9, -0.2], 5: [2.6, -1.6]}}
    them: {robots: {0: [4.3, 0], 1: [1.9, -0.5], 2: [2.6, -0.3], 3: [2.2, 0.8], 4: [1.8, -1.4], 5: [2.9, 0.4]}}
    expect: {situation: attack_free_kick, tasks: {attacker: 1, ball_handler: 1, defender: 1, distractor: 1, supporter: 1}, roles: {0: keeper, 1: ball_handler, 2: attacker, 3: supporter, 4: defender, 5: distractor}}
  - t: 7.5
    note: "In their third: ball handler, two support attackers, two defenders stay back."
    referee: normal_start
    ball: [2.6, 0.6]
    us: {robots: {0: [-4.3, 0], 1: [2.45, 0.6], 2: [2.7, -1.3], 3: [2.1, 1.9], 4: [-3, 0.2], 5: [-2.6, -0.4]}}
    them: {robots: {0: [4.3, 0.1], 1: [2.9, 0.3], 2: [1.3, 0.2], 3: [3, 1], 4: [2, -1.2], 5: [3.2, -0.5]}}
    expect: {situation: attack, tasks: {ball_handler: 1, defender: 2, supporter: 2}, roles: {0: keeper, 1: ball_handler, 2: supporter, 3: supporter, 4: defender, 5: defender}}
