# Issue 8: hysteresis margins are metres: beyond 1 km is a mistake.
roles:
  marker: {color: "#9467bd", description: Covers an item.}
  idle:   {color: "#bcbd22", description: No task.}
idle: idle
assignment:
  hysteresis: 1.0e+300
situations:
  - name: always
    tasks: []
