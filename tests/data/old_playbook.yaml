# The shipped playbook before the rulebook (rolecall 0.2.0): kept as a test fixture, the
# baseline that relies on the safety net (its points break the SSL rules in half the worlds).
# rolecall default playbook
#
# The RoboCup 2017 task set of the STOx's 2018 ETDP (Defender, Ball Handler, Marker, Supporter,
# Attacker, Distractor, Clearer) over every referee situation. Distances are metres; we always
# defend the goal at negative x. Format: rules/README.md.
name: rolecall default playbook
description: >
  The STOx 2018 task set. The keeper has its own task; every other available robot gets a task
  from the first situation that applies, by the minimax assignment; robots left over are idle.

roles:
  keeper:       {color: "#7f7f7f", description: "Guards the goal from the goal line; never in the assignment."}
  defender:     {color: "#1f77b4", description: "Blocks the shot on the edge of our defence area, between ball and goal."}
  ball_handler: {color: "#d62728", description: "Goes to the ball: takes it, kicks it, or stands as the wall in their set pieces."}
  marker:       {color: "#9467bd", description: "Covers a dangerous opponent, standing in its passing or shooting lane."}
  clearer:      {color: "#ff7f0e", description: "Waits between the ball and our goal to clear a loose or passed ball."}
  supporter:    {color: "#2ca02c", description: "Supports the play from an open spot, ready to receive a pass."}
  attacker:     {color: "#17becf", description: "Moves up to a shooting spot in front of their defence area."}
  distractor:   {color: "#e377c2", description: "Draws markers away from the ball side with a decoy run."}
  idle:         {color: "#bcbd22", description: "No task this frame (the paper's routine tasks): holds its place."}

idle: idle

keeper:
  role: keeper
  at: keeper_spot

assignment:
  tiebreak: sum        # among assignments with the shortest longest trip, the least total distance
  hysteresis: 0.15     # metres: switch only when the new assignment is better by more than this

define:
  our_goal: field.our_goal
  their_goal: field.their_goal

  # Distance from each team's nearest robot to the ball (99 m when a team has nobody on the field).
  us_to_ball: min([99] + map(us.field_players, to=dist(it, ball.pos)))
  them_to_ball: min([99] + map(them.robots, to=dist(it, ball.pos)))

  # Who has the ball; "loose" when nobody is within 45 cm. 10 cm of hysteresis.
  possession:
    choose:
      us: us_to_ball
      them: them_to_ball
      loose: 0.45
    margin: 0.1

  # Where the ball is along the field: our third, the middle third, their third.
  zone:
    choose:
      back: ball.pos.x + field.length / 6
      middle: max(-field.length / 6 - ball.pos.x, ball.pos.x - field.length / 6)
      front: field.length / 6 - ball.pos.x
    margin: 0.3

  ball_half:
    choose: {ours: ball.pos.x, theirs: -ball.pos.x}
    margin: 0.2

  # The side the ball is on (positive y is left, facing their goal); far_y is the other side's sign.
  ball_side:
    choose: {left: -ball.pos.y, right: ball.pos.y}
    margin: 0.3
  far_y: "-1 if ball_side == 'left' else 1"

  # Opponents ranked by danger: near our goal and near the ball first. The one on the ball is the
  # ball handler's business, not a marker's: closer than 0.4 m it ranks later, smoothly (a hard
  # cut would let a millimetre of noise flip it). An opponent overtakes another only by 30 cm.
  threats:
    rank: them.field_players
    by: dist(it, our_goal) + 0.5 * dist(it, ball.pos) + 4 * max(0, 0.4 - dist(it, ball.pos))
    margin: 0.3

  keeper_spot: (our_goal.x + 0.15, clamp(ball.pos.y * 0.3, 0.1 - field.goal_width / 2, field.goal_width / 2 - 0.1))

  # Shot line from our goal to the ball, and the defenders' spot where it leaves the defence area.
  block_dir: "unit(ball.pos - our_goal) if dist(ball.pos, our_goal) > 0.01 else (1, 0)"
  defense_spot: defense_edge(ball.pos, margin=0.2)
  side_step: rotate(block_dir, 1.5708) * 0.13

  # Set pieces against us: the wall stands 0.65 m from the ball on the goal side (rule: 0.5 m).
  wall_spot: clamp_field(toward(ball.pos, our_goal, 0.65), margin=-0.1)
  clear_spot: clamp_field(lerp(ball.pos, our_goal, 0.45), margin=-0.2)
  press_spot: toward(ball.pos, our_goal, 0.15)

  # Our own attack.
  kick_spot: toward(ball.pos, their_goal, -0.15)
  receive_x: clamp(ball.pos.x + 1.8, 1.5 - field.half_length, field.half_length - field.defense_depth - 0.5)
  support_spot: (receive_x, far_y * field.half_width * 0.45)
  support_spot_2: (clamp(ball.pos.x + 0.9, 1.0 - field.half_length, field.half_length - field.defense_depth - 0.4), -far_y * field.half_width * 0.7)
  attack_spot: (field.half_length - field.defense_depth - 0.6, far_y * field.defense_width * 0.3)
  distract_spot: (field.half_length - field.defense_depth - 0.5, -far_y * field.half_width * 0.65)
  outlet_spot: (clamp(ball.pos.x + 2.5, -1.0, field.half_length - field.defense_depth - 0.5), far_y * field.half_width * 0.6)

situations:
  - name: halt
    description: Halt or timeout; robots must not move, nobody gets a task.
    when: referee in ['halt', 'timeout_us', 'timeout_them']
    tasks: []

  - name: ball_placement_us
    description: We place the ball; the ball handler fetches it, a supporter waits at the spot.
    when: referee == 'ball_placement_us'
    tasks:
      - role: ball_handler
        at: ball.pos
      - role: supporter
        name: receiver
        at: "placement if placement != none else ball.pos"
      - role: defender
        at: defense_spot
      - role: marker
        for_each: threats
        at: toward(it.pos, our_goal, 0.4)

  - name: ball_placement_them
    description: They place the ball; we keep away and cover.
    when: referee == 'ball_placement_them'
    tasks:
      - role: defender
        at: defense_spot + side_step
      - role: defender
        at: defense_spot - side_step
      - role: marker
        for_each: threats
        at: toward(it.pos, our_goal, 0.4)

  - name: kickoff_us
    when: referee == 'prepare_kickoff_us'
    tasks:
      - role: ball_handler
        at: (-0.2, 0)
      - role: attacker
        at: (-0.25, field.half_width * 0.5)
      - role: attacker
        at: (-0.25, -field.half_width * 0.5)
      - role: defender
        at: defense_spot + side_step
      - role: defender
        at: defense_spot - side_step
      - role: supporter
        for_each: "[1, -1, 0.5, -0.5, 0]"
        at: (-field.half_length * 0.45, it * field.half_width * 0.6)

  - name: kickoff_them
    description: Their kick-off; we stay in our half and outside the centre circle.
    when: referee == 'prepare_kickoff_them'
    tasks:
      - role: defender
        at: defense_spot + side_step
      - role: defender
        at: defense_spot - side_step
      - role: clearer
        at: (-0.8, 0)
      - role: marker
        for_each: threats
        at: (min(toward(it.pos, our_goal, 0.5).x, -0.7), toward(it.pos, our_goal, 0.5).y)

  - name: penalty_us
    description: Our penalty; the kicker at the ball, everybody else 1 m behind it.
    when: referee == 'prepare_penalty_us'
    tasks:
      - role: ball_handler
        at: kick_spot
      - role: supporter
        for_each: "[1, -1, 2, -2, 3, -3, 4, -4, 5, -5]"
        at: (ball.pos.x - 1.3, it * 0.45)

  - name: penalty_them
    description: Their penalty; everybody but our keeper 1 m behind the ball, ready for a rebound.
    when: referee == 'prepare_penalty_them'
    tasks:
      - role: clearer
        at: (ball.pos.x + 1.3, 0)
      - role: defender
        for_each: "[1, -1, 2, -2, 3, -3, 4, -4, 5]"
        at: (ball.pos.x + 1.3, it * 0.45)

  - name: attack_free_kick
    description: Our free kick (the paper's Fig. 3, yellow); the distractor pulls markers away.
    when: referee in ['direct_free_us', 'indirect_free_us']
    tasks:
      - role: ball_handler
        at: kick_spot
      - role: supporter
        at: support_spot
      - role: attacker
        at: attack_spot
      - role: distractor
        at: distract_spot
      - role: defender
        at: defense_spot
      - role: supporter
        at: support_spot_2
      - role: marker
        for_each: threats
        at: toward(it.pos, our_goal, 0.4)

  - name: defend_free_kick
    description: Their free kick (Fig. 3, blue; Fig. 6 start); a wall, markers on the pass lanes.
    when: referee in ['direct_free_them', 'indirect_free_them']
    tasks:
      - role: ball_handler
        at: wall_spot
      - role: marker
        for_each: threats[:2]
        at: toward(it.pos, ball.pos, 0.35)
      - role: clearer
        at: clear_spot
      - role: defender
        at: defense_spot
      - role: defender
        at: defense_spot - side_step
      - role: marker
        for_each: threats[2:]
        at: toward(it.pos, ball.pos, 0.35)

  - name: stop
    description: Stopped game; keep 0.5 m from the ball and cover.
    when: referee == 'stop'
    tasks:
      - role: ball_handler
        at: wall_spot
      - role: defender
        at: defense_spot
      - role: marker
        for_each: threats[:2]
        at: toward(it.pos, our_goal, 0.4)
      - role: supporter
        at: outlet_spot
      - role: defender
        at: defense_spot - side_step
      - role: marker
        for_each: threats[2:]
        at: toward(it.pos, our_goal, 0.4)

  - name: attack
    description: Open play with the ball; the back line stays, the front grows as the ball goes up.
    when: possession == 'us'
    tasks:
      - role: ball_handler
        at: kick_spot
      - role: supporter
        at: support_spot
      - role: marker
        for_each: threats[:1]
        when: zone == 'back'
        at: toward(it.pos, our_goal, 0.4)
      - role: attacker
        name: attacker       # one key for both attacker lines: the robot keeps it as zone changes
        when: zone == 'middle'
        at: attack_spot
      - role: supporter
        when: zone == 'front'
        at: support_spot_2
      - role: defender
        at: defense_spot + side_step
      - role: defender
        at: defense_spot - side_step
      - role: attacker
        name: attacker
        when: zone != 'middle'
        at: attack_spot
      - role: distractor
        at: distract_spot
      - role: marker
        for_each: threats[1:]
        at: toward(it.pos, our_goal, 0.4)

  - name: defend_own_half
    description: Open play, ball not ours, in our half; press the ball, clear, close the goal.
    when: ball_half == 'ours'
    tasks:
      - role: ball_handler
        at: press_spot
      - role: clearer
        at: clear_spot
      - role: marker
        for_each: threats[:1]
        at: toward(it.pos, our_goal, 0.4)
      - role: defender
        at: defense_spot + side_step
      - role: defender
        at: defense_spot - side_step
      - role: marker
        for_each: threats[1:]
        at: toward(it.pos, our_goal, 0.4)

  - name: defend_their_half
    description: Open play, ball not ours, in their half; press high, mark, keep an outlet.
    tasks:
      - role: ball_handler
        at: press_spot
      - role: marker
        for_each: threats[:2]
        at: toward(it.pos, ball.pos, 0.4)
      - role: defender
        at: defense_spot
      - role: supporter
        at: outlet_spot
      - role: marker
        for_each: threats[2:]
        at: toward(it.pos, ball.pos, 0.4)
      - role: defender
        at: defense_spot - side_step
