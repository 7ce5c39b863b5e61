# Rules for counter_press_moving.yaml: a loose ball in midfield, robots assigned by the time
# they need to stop on their task point (cost: time), not by distance. Format: rules/README.md.
name: counter-press by time to reach
description: >
  One situation, a loose ball: press it, run to the outlet, mark the two nearest threats to our
  goal, hold the defence-area edge. The minimax minimises the latest arrival.

roles:
  keeper:       {color: "#7f7f7f", description: "Guards the goal; never in the assignment."}
  ball_handler: {color: "#d62728", description: "Presses the loose ball."}
  supporter:    {color: "#2ca02c", description: "Runs to the outlet spot for the counter."}
  marker:       {color: "#9467bd", description: "Covers a dangerous opponent on our side."}
  defender:     {color: "#1f77b4", description: "Holds the defence-area edge."}
  idle:         {color: "#bcbd22", description: "No task this frame."}
idle: idle

keeper:
  role: keeper
  at: (field.our_goal.x + 0.15, 0)

assignment:
  tiebreak: sum
  cost: time            # seconds to stop on the task point, from position and velocity
  hysteresis: 0.1       # seconds
  motion: {max_speed: 3.0, max_acceleration: 3.0}   # m/s, m/s², both teams

define:
  our_goal: field.our_goal
  threats:
    rank: them.field_players
    by: dist(it, our_goal)
    margin: 0.3

situations:
  - name: loose_ball
    tasks:
      - role: ball_handler
        at: toward(ball.pos, our_goal, 0.15)
      - role: supporter
        name: outlet
        at: (field.half_length * 0.65, -field.half_width * 0.6)
      - role: marker
        for_each: threats[:2]
        at: toward(it.pos, our_goal, 0.4)
      - role: defender
        at: defense_edge(ball.pos, margin=0.2)
