"""Playbooks, worlds and moves that more than one test module uses."""

from __future__ import annotations

from pathlib import Path

from rolecall.rules import Vec

SCENARIOS = Path(__file__).resolve().parent.parent / "static" / "scenarios"
FIG6 = SCENARIOS / "fig6_sequence.yaml"

# Fig. 6's first moment: robot 4 is the clearer, robot 5 the defender. Dragging 4 toward the
# defender's point and 5 toward the clearer's makes the swap the optimum before it beats the
# held pairs by the margin (0.15 m): for a while the board holds 4 clearer, 5 defender.
DRAG = {4: (Vec(-2.9, 0.6), Vec(-3.25, 0.5)), 5: (Vec(-3.4, 0.4), Vec(-2.95, 0.62))}
HELD_STEP = 7  # of 10: the first step where the board holds the old pairs

CLOSE = """
name: close to the ball
roles:
  keeper: {color: "#7f7f7f", description: Guards the goal.}
  ball_handler: {color: "#d62728", description: Goes to the ball.}
  idle: {color: "#bcbd22", description: No task.}
idle: idle
keeper:
  role: keeper
  at: (field.our_goal.x + 0.15, 0)
situations:
  - name: anything
    tasks:
      - role: ball_handler
        at: ball.pos + (-0.2, 0)
"""
"""A coach's rules that rely on the safety net: the ball handler 0.2 m behind the ball."""

# Puts its marker 0.35 m from the kicker toward the ball, as the old playbook did: inside the
# 0.5 m circle whenever the kicker stands near the ball.
CLOSE_MARKER = """
roles:
  keeper: {color: "#111111"}
  marker: {color: "#222222"}
  idle: {color: "#333333"}
idle: idle
keeper: {role: keeper, at: "(field.our_goal.x + 0.1, 0)"}
situations:
  - name: defend
    when: referee == 'direct_free_them'
    tasks:
      - role: marker
        for_each: them.field_players
        at: toward(it.pos, ball.pos, 0.35)
  - name: play
    tasks: []
"""

WORLD = """field: division_b
referee: direct_free_them
us: {color: yellow, keeper: 0, robots: {0: [-4.3, 0], 1: [-1, 1]}}
them: {color: blue, keeper: 0, robots: {0: [4.3, 0], 1: [0.6, 0.2]}}
ball: [0.3, 0]
"""

RULEBOOK_COLORS = {"keeper": "#7f7f7f", "ball_handler": "#d62728", "idle": "#bcbd22"}
"""Role colours for the CLOSE playbook's board tests."""
