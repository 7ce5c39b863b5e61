# Issue 8: for_each with long string keys kept 197 MB a frame in the timeline history.
# A task key is an id: at most 64 characters.
roles:
  marker: {color: "#9467bd", description: Covers an item.}
  idle:   {color: "#bcbd22", description: No task.}
idle: idle
define:
  s0: "'xxxxxxxxxx'"
  s1: s0 + s0 + s0 + s0 + s0 + s0 + s0 + s0 + s0 + s0
  s: s1 + s1 + s1 + s1 + s1 + s1 + s1 + s1 + s1 + s1
situations:
  - name: always
    tasks:
      - role: marker
        for_each: range(1000)
        key: s + 'k'
        at: (0, 0)
