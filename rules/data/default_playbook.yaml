# rolecall default playbook
#
# The RoboCup 2017 task set of the STOx's 2018 ETDP (Defender, Ball Handler, Marker, Supporter,
# Attacker, Distractor, Clearer) over every referee situation. Distances are metres; we always
# defend the goal at negative x. Format: rules/README.md.
#
# Legal by its own logic: every point keeps the SSL rules (../shared/SSL-RULES.md; measured
# from the robot's edge) with 4 cm to spare, our robots 0.22 m apart and 0.22 m from every
# opponent robot (a target closer would be inside it), inside the field lines unless the ball is
# near, never behind our goal line, without relying on the planner's safety net. Each situation lists its points in priority order and spreads them with
# spread(..., gap, avoid=keep_out): a point already legal stays, one that is not moves to the
# nearest legal place. `rolecall audit` and tests/rules/sslrules/test_legal_property.py check it on thousands of
# random legal worlds.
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

  # --- The rules, as shapes to keep out of (4 cm to spare; robots 0.22 m apart) ---------------
  r: field.robot_radius
  room: 0.04
  gap: 2 * r + 0.04
  ball_circle: circle(ball.pos, 0.5 + r + room)            # stop, their free kick and kick-off
  our_area: defense_area(margin=r + room)                  # field players stay fully outside
  their_band: defense_area(side='theirs', margin=0.2 + r + room)   # stop and free kicks
  walls: off_field(margin=field.boundary - r - room)       # the field margin ...
  goals: "[goal(margin=r + room), goal(side='theirs', margin=r + room), walls]"   # ... and the goals
  # Every field player keeps out of the opponents' robots, stays wholly inside the lines
  # (unless the ball is within 1 m: where the ball is a robot may step out) and never behind
  # our goal line.
  opponents: map(them.robots, to=circle(it.pos, gap))
  lines: off_field(-r - room, except_near=ball.pos, radius=1)
  behind_our_line: half_plane((r + room - field.half_length, 0), (-1, 0))
  placement_spot: "placement if placement != none else ball.pos"
  placement_lane: corridor(ball.pos, placement_spot, 0.5 + r + room)
  their_half: half_plane((-r - room, 0), (1, 0))          # kick-off: stay in our half ...
  centre_circle: circle(field.center, field.center_radius + r + room)   # ... outside the circle
  # 1 m behind the penalty ball (never leaving less than half a metre of field to stand on,
  # should the ball be dragged off its mark)
  behind_their_penalty: half_plane((min(ball.pos.x + 1 + r + room, field.half_length - 0.5), 0), (-1, 0))
  behind_our_penalty: >
    half_plane((max(ball.pos.x - 1 - r - room, field.defense_depth + 0.5 - field.half_length), 0), (1, 0))
  # The shapes our field players keep out of, for the rules that hold now (rules_for is the
  # command whose position rules hold: a set piece until the ball is in play).
  keep_out: >
    goals + ([ball_circle, our_area, their_band]
    if rules_for in ['stop', 'direct_free_them', 'indirect_free_them']
    else [our_area, their_band] if rules_for in ['direct_free_us', 'indirect_free_us']
    else [their_half, centre_circle, ball_circle, our_area]
    if rules_for in ['prepare_kickoff_them', 'prepare_kickoff_us']
    else [behind_their_penalty, our_area] if rules_for == 'prepare_penalty_them'
    else [behind_our_penalty, our_area] if rules_for == 'prepare_penalty_us'
    else [placement_lane, our_area] if rules_for == 'ball_placement_them'
    else [our_area])

  # The keeper: where it is at halt (nobody moves); on the goal line between the posts at their
  # penalty, else 15 cm in front of it,
  # kept from the ball (stop, their free kick and kick-off), from the placement corridor, and
  # out of our placer's way.
  keeper_y: clamp(ball.pos.y * 0.3, 0.1 - field.goal_width / 2, field.goal_width / 2 - 0.1)
  keeper_spot: >
    (us.keeper.pos if us.keeper != none else our_goal) if rules_for == 'halt'
    else (our_goal.x, keeper_y) if rules_for == 'prepare_penalty_them'
    else outside((our_goal.x + 0.15, keeper_y),
                 opponents + ([ball_circle, walls]
                 if rules_for in ['stop', 'direct_free_them', 'indirect_free_them', 'prepare_kickoff_them']
                 else [placement_lane, walls] if rules_for == 'ball_placement_them'
                 else [circle(placer_spot, gap), walls] if rules_for == 'ball_placement_us'
                 else [walls]))
  # Every field player also keeps its distance from the keeper.
  clear_of_keeper: keep_out + opponents + [lines, behind_our_line, circle(keeper_spot, gap)]

  # Defenders on the line 0.2 m from our defence area, between ball and goal: one on the shot
  # line (and one beside it), or two side by side; along the line, so they never overlap.
  defense_spot: defense_line(ball.pos, 0, margin=0.2)
  defense_next: defense_line(ball.pos, -gap, margin=0.2)
  defense_left: defense_line(ball.pos, 0.13, margin=0.2)
  defense_right: defense_line(ball.pos, -0.13, margin=0.2)

  # Set pieces against us: the wall 0.65 m from the ball on the goal side (rule: 0.5 m).
  wall_spot: toward(ball.pos, our_goal, 0.65)
  clear_spot: lerp(ball.pos, our_goal, 0.45)
  press_spot: toward(ball.pos, our_goal, 0.15)

  # Our own attack.
  # Behind the ball, around an opponent standing there (not touching the ball).
  kick_spot: outside(toward(ball.pos, their_goal, -0.15), opponents + [circle(ball.pos, r + 0.03 + room)])
  receive_x: clamp(ball.pos.x + 1.8, 1.5 - field.half_length, field.half_length - field.defense_depth - 0.5)
  support_spot: (receive_x, far_y * field.half_width * 0.45)
  support_spot_2: (clamp(ball.pos.x + 0.9, 1.0 - field.half_length, field.half_length - field.defense_depth - 0.4), -far_y * field.half_width * 0.7)
  attack_spot: (field.half_length - field.defense_depth - 0.6, far_y * field.defense_width * 0.3)
  distract_spot: (field.half_length - field.defense_depth - 0.5, -far_y * field.half_width * 0.65)
  outlet_spot: (clamp(ball.pos.x + 2.5, -1.0, field.half_length - field.defense_depth - 0.5), far_y * field.half_width * 0.6)

  # Markers stand between their opponent and our goal (or the ball), mark_distance from it (where
  # that spot breaks a rule, the nearest legal spot still that far from it). An opponent in or
  # by our defence area is covered from the defenders' line, outside the area, on its ray from
  # our goal.
  mark_distance: 0.4
  goal_side: >
    map(threats, to=defense_line(it.pos, 0, margin=0.2)
        if in_defense_area(it.pos, margin=mark_distance + r + room)
        else mark(it, our_goal, mark_distance, avoid=clear_of_keeper))
  # Toward the ball without avoid: a spot in the ball's circle lies on the line between two
  # equally near points of the marking circle, and the choice would flip with vision noise;
  # spread() below moves it out of the circle, clear of the opponents.
  ball_side_marks: map(threats, to=mark(it, ball.pos, mark_distance))

  # Each situation's points in priority order, spread 0.22 m apart outside the shapes.
  # Markers come last; a marker task finds its point by its opponent's place among the threats.
  placement_us_spots: >
    spread([placement_spot, defense_spot] + goal_side, gap,
           avoid=clear_of_keeper + [circle(placer_spot, gap)])
  placer_spot: outside(ball.pos, goals + opponents)       # the placer may enter our area
  placement_them_spots: spread([defense_left, defense_right] + goal_side, gap, avoid=clear_of_keeper)
  kickoff_us_spots: >
    spread([(-0.25, field.half_width * 0.5), (-0.25, -field.half_width * 0.5), defense_left, defense_right,
            (-field.half_length * 0.45, field.half_width * 0.6), (-field.half_length * 0.45, -field.half_width * 0.6),
            (-field.half_length * 0.45, field.half_width * 0.3), (-field.half_length * 0.45, -field.half_width * 0.3),
            (-field.half_length * 0.45, 0)], gap,
           avoid=clear_of_keeper + [circle(kick_spot, gap)])
  # At their kick-off a marker covers its opponent from our side of the half-way line.
  kickoff_marks: map(threats, to=(min(toward(it.pos, our_goal, 0.5).x, -0.25), toward(it.pos, our_goal, 0.5).y))
  kickoff_them_spots: >
    spread([defense_left, defense_right, (-0.8, 0)] + kickoff_marks, gap, avoid=clear_of_keeper)
  penalty_us_spots: >
    spread(map([1, -1, 2, -2, 3, -3, 4, -4, 5, -5], to=(ball.pos.x - 1.3, it * 0.45)), gap,
           avoid=clear_of_keeper + [circle(kick_spot, gap)])
  penalty_them_spots: >
    spread(map([0, 1, -1, 2, -2, 3, -3, 4, -4, 5], to=(ball.pos.x + 1.3, it * 0.45)), gap,
           avoid=clear_of_keeper)
  free_kick_us_spots: >
    spread([support_spot, attack_spot, distract_spot, defense_spot, support_spot_2] + goal_side, gap,
           avoid=clear_of_keeper + [circle(kick_spot, gap)])
  free_kick_them_spots: >
    spread([wall_spot] + ball_side_marks[:2] + [clear_spot, defense_spot, defense_next]
           + ball_side_marks[2:], gap, avoid=clear_of_keeper)
  stop_spots: >
    spread([wall_spot, defense_spot] + goal_side[:2] + [outlet_spot, defense_next] + goal_side[2:],
           gap, avoid=clear_of_keeper)
  attack_spots: >
    spread([kick_spot, support_spot, attack_spot, support_spot_2, defense_left, defense_right,
            distract_spot] + goal_side, gap, avoid=clear_of_keeper)
  own_half_spots: >
    spread([press_spot, clear_spot, defense_left, defense_right] + goal_side, gap, avoid=clear_of_keeper)
  their_half_spots: >
    spread([press_spot, outlet_spot, defense_spot, defense_next] + ball_side_marks, gap,
           avoid=clear_of_keeper)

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
        at: placer_spot
      - role: supporter
        name: receiver
        at: placement_us_spots[0]
      - role: defender
        at: placement_us_spots[1]
      - role: marker
        for_each: threats
        at: placement_us_spots[2 + index_of(threats, it)]

  - name: ball_placement_them
    description: They place the ball; we keep 0.5 m from its corridor and cover.
    when: referee == 'ball_placement_them'
    tasks:
      - role: defender
        at: placement_them_spots[0]
      - role: defender
        at: placement_them_spots[1]
      - role: marker
        for_each: threats
        at: placement_them_spots[2 + index_of(threats, it)]

  - name: kickoff_us
    description: Our kick-off (and its normal start, until the ball is in play).
    when: rules_for == 'prepare_kickoff_us'
    tasks:
      - role: ball_handler
        at: kick_spot
      - role: attacker
        at: kickoff_us_spots[0]
      - role: attacker
        at: kickoff_us_spots[1]
      - role: defender
        at: kickoff_us_spots[2]
      - role: defender
        at: kickoff_us_spots[3]
      - role: supporter
        for_each: "[4, 5, 6, 7, 8]"
        key: it - 3
        at: kickoff_us_spots[it]

  - name: kickoff_them
    description: Their kick-off; we stay in our half and outside the centre circle, markers spread.
    when: rules_for == 'prepare_kickoff_them'
    tasks:
      - role: defender
        at: kickoff_them_spots[0]
      - role: defender
        at: kickoff_them_spots[1]
      - role: clearer
        at: kickoff_them_spots[2]
      - role: marker
        for_each: threats
        at: kickoff_them_spots[3 + index_of(threats, it)]

  - name: penalty_us
    description: Our penalty; the kicker at the ball, everybody else 1 m behind it.
    when: rules_for == 'prepare_penalty_us'
    tasks:
      - role: ball_handler
        at: kick_spot
      - role: supporter
        for_each: range(10)
        key: "[1, -1, 2, -2, 3, -3, 4, -4, 5, -5][it]"
        at: penalty_us_spots[it]

  - name: penalty_them
    description: Their penalty; our keeper on the line, everybody else 1 m behind the ball.
    when: rules_for == 'prepare_penalty_them'
    tasks:
      - role: clearer
        at: penalty_them_spots[0]
      - role: defender
        for_each: "[1, 2, 3, 4, 5, 6, 7, 8, 9]"
        key: "[1, -1, 2, -2, 3, -3, 4, -4, 5][it - 1]"
        at: penalty_them_spots[it]

  - name: attack_free_kick
    description: Our free kick (the paper's Fig. 3, yellow); the distractor pulls markers away.
    when: rules_for in ['direct_free_us', 'indirect_free_us']
    tasks:
      - role: ball_handler
        at: kick_spot
      - role: supporter
        at: free_kick_us_spots[0]
      - role: attacker
        at: free_kick_us_spots[1]
      - role: distractor
        at: free_kick_us_spots[2]
      - role: defender
        at: free_kick_us_spots[3]
      - role: supporter
        at: free_kick_us_spots[4]
      - role: marker
        for_each: threats
        at: free_kick_us_spots[5 + index_of(threats, it)]

  - name: defend_free_kick
    description: Their free kick (Fig. 3, blue; Fig. 6 start); a wall, markers on the pass lanes.
    when: rules_for in ['direct_free_them', 'indirect_free_them']
    tasks:
      - role: ball_handler
        at: free_kick_them_spots[0]
      - role: marker
        for_each: threats[:2]
        at: free_kick_them_spots[1 + index_of(threats, it)]
      - role: clearer
        at: free_kick_them_spots[min(2, len(threats)) + 1]
      - role: defender
        at: free_kick_them_spots[min(2, len(threats)) + 2]
      - role: defender
        at: free_kick_them_spots[min(2, len(threats)) + 3]
      - role: marker
        for_each: threats[2:]
        at: free_kick_them_spots[4 + index_of(threats, it)]

  - name: stop
    description: Stopped game; keep 0.5 m from the ball and cover.
    when: referee == 'stop'
    tasks:
      - role: ball_handler
        at: stop_spots[0]
      - role: defender
        at: stop_spots[1]
      - role: marker
        for_each: threats[:2]
        at: stop_spots[2 + index_of(threats, it)]
      - role: supporter
        at: stop_spots[min(2, len(threats)) + 2]
      - role: defender
        at: stop_spots[min(2, len(threats)) + 3]
      - role: marker
        for_each: threats[2:]
        at: stop_spots[4 + index_of(threats, it)]

  - name: attack
    description: Open play with the ball; the back line stays, the front grows as the ball goes up.
    when: possession == 'us'
    tasks:
      - role: ball_handler
        at: attack_spots[0]
      - role: supporter
        at: attack_spots[1]
      - role: marker
        for_each: threats[:1]
        when: zone == 'back'
        at: attack_spots[7 + index_of(threats, it)]
      - role: attacker
        name: attacker       # one key for both attacker lines: the robot keeps it as zone changes
        when: zone == 'middle'
        at: attack_spots[2]
      - role: supporter
        when: zone == 'front'
        at: attack_spots[3]
      - role: defender
        at: attack_spots[4]
      - role: defender
        at: attack_spots[5]
      - role: attacker
        name: attacker
        when: zone != 'middle'
        at: attack_spots[2]
      - role: distractor
        at: attack_spots[6]
      - role: marker
        for_each: threats[1:]
        at: attack_spots[7 + index_of(threats, it)]

  - name: defend_own_half
    description: Open play, ball not ours, in our half; press the ball, clear, close the goal.
    when: ball_half == 'ours'
    tasks:
      - role: ball_handler
        at: own_half_spots[0]
      - role: clearer
        at: own_half_spots[1]
      - role: marker
        for_each: threats[:1]
        at: own_half_spots[4 + index_of(threats, it)]
      - role: defender
        at: own_half_spots[2]
      - role: defender
        at: own_half_spots[3]
      - role: marker
        for_each: threats[1:]
        at: own_half_spots[4 + index_of(threats, it)]

  - name: defend_their_half
    description: Open play, ball not ours, in their half; press high, mark, keep an outlet.
    tasks:
      - role: ball_handler
        at: their_half_spots[0]
      - role: marker
        for_each: threats[:2]
        at: their_half_spots[4 + index_of(threats, it)]
      - role: defender
        at: their_half_spots[2]
      - role: supporter
        at: their_half_spots[1]
      - role: marker
        for_each: threats[2:]
        at: their_half_spots[4 + index_of(threats, it)]
      - role: defender
        at: their_half_spots[3]
