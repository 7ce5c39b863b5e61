# Issue 8: a point of 1.7e308 m overflowed the distances to inf; the solver then failed.
roles:
  marker: {color: "#9467bd", description: Covers an item.}
  idle:   {color: "#bcbd22", description: No task.}
idle: idle
situations:
  - name: always
    tasks:
      - role: marker
        at: (1.7e308, 1.7e308)
