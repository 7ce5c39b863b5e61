# Issue 8: the same as a YAML pair of numbers.
roles:
  marker: {color: "#9467bd", description: Covers an item.}
  idle:   {color: "#bcbd22", description: No task.}
idle: idle
situations:
  - name: always
    tasks:
      - role: marker
        at: [1.7e308, 1.7e308]
