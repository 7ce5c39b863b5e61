# Issue 8: a point computed at run time that is absurd (or not finite) never reaches the solver.
roles:
  marker: {color: "#9467bd", description: Covers an item.}
  idle:   {color: "#bcbd22", description: No task.}
idle: idle
situations:
  - name: always
    tasks:
      - role: marker
        at: (ball.pos.x * 1e300 + 1e300, 0)
