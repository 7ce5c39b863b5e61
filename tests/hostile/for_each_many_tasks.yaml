# Issue 8: one for_each over 10,000 items made 10,000 tasks a frame (a team has 16 robots;
# a frame may make 256).
roles:
  marker: {color: "#9467bd", description: Covers an item.}
  idle:   {color: "#bcbd22", description: No task.}
idle: idle
situations:
  - name: always
    tasks:
      - role: marker
        for_each: range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000)
        at: (it / 10000, 0)
