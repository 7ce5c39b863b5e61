# The Fig. 6 sequence as shipped before the rulebook (keyframes only, no expectations): the
# old playbook (old_playbook.yaml) holds its roles at frame 2, which tests/app/test_cli.py uses.
name: "Fig. 6 play"
field: division_b
frames:
  - t: 0.0
    note: "Their free kick in our half: wall, two markers on the pass lanes, clearer, defender."
    referee: direct_free_them
    ball: [-1.5, 1.2]
    us: {color: yellow, keeper: 0, robots: {0: [-4.3, 0], 1: [-2.05, 0.95], 2: [-2.35, -0.3], 3: [-2, 1.55], 4: [-2.9, 0.6], 5: [-3.4, 0.4]}}
    them: {color: blue, keeper: 0, robots: {0: [4.3, 0], 1: [-1.3, 1.35], 2: [-2.5, -0.5], 3: [-2.2, 1.8], 4: [0.5, -1], 5: [1.5, 0.5]}}
  - t: 1.5
    note: "They pass to 3, who dribbles at our goal: press, clear, mark, two defenders."
    referee: normal_start
    ball: [-2.45, 1.7]
    us: {robots: {0: [-4.3, 0.1], 1: [-2.2, 1.1], 2: [-2.45, -0.25], 3: [-2.55, 1.55], 4: [-3, 0.7], 5: [-3.4, 0.35]}}
    them: {robots: {0: [4.3, 0], 1: [-1.4, 0.9], 2: [-2.6, -0.45], 3: [-2.35, 1.8], 4: [0.2, -0.8], 5: [1.2, 0.3]}}
  - t: 3.0
    note: "We win the ball deep in our half: the back line stays, one supporter, one marker."
    referee: normal_start
    ball: [-2.1, 0.8]
    us: {robots: {0: [-4.3, 0.1], 1: [-2.2, 0.75], 2: [-2.3, -0.3], 3: [-2.6, 1.3], 4: [-2.9, 0.6], 5: [-3.4, 0.3]}}
    them: {robots: {0: [4.3, 0], 1: [-1.5, 0.7], 2: [-2.6, -0.4], 3: [-2.3, 1.6], 4: [0, -0.7], 5: [1, 0.2]}}
  - t: 4.5
    note: "We carry it to the centre: the marker becomes an attacker."
    referee: normal_start
    ball: [0, 0.5]
    us: {robots: {0: [-4.3, 0.05], 1: [-0.15, 0.45], 2: [0.9, -1.1], 3: [2, -0.3], 4: [-2.6, 0.4], 5: [-3.2, 0.2]}}
    them: {robots: {0: [4.3, 0], 1: [-0.8, 0.9], 2: [-1.6, -0.3], 3: [-1.2, 1.5], 4: [0.8, -0.6], 5: [1.5, 0.3]}}
  - t: 6.0
    note: "Fouled in their half: our free kick, with a distractor (the paper's Fig. 3 for yellow)."
    referee: direct_free_us
    ball: [1.2, -0.8]
    us: {robots: {0: [-4.3, 0], 1: [1, -0.85], 2: [1.9, 1.1], 3: [2.7, 0.9], 4: [-2.9, -0.2], 5: [2.6, -1.6]}}
    them: {robots: {0: [4.3, 0], 1: [1.9, -0.5], 2: [2.6, -0.3], 3: [2.2, 0.8], 4: [1.8, -1.4], 5: [2.9, 0.4]}}
  - t: 7.5
    note: "In their third: ball handler, two support attackers, two defenders stay back."
    referee: normal_start
    ball: [2.6, 0.6]
    us: {robots: {0: [-4.3, 0], 1: [2.45, 0.6], 2: [2.7, -1.3], 3: [2.1, 1.9], 4: [-3, 0.2], 5: [-2.6, -0.4]}}
    them: {robots: {0: [4.3, 0.1], 1: [2.9, 0.3], 2: [1.3, 0.2], 3: [3, 1], 4: [2, -1.2], 5: [3.2, -0.5]}}
