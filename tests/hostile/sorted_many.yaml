# Issue 8: sorted() called hundreds of times in one definition escaped the work budget (2 s).
roles:
  marker: {color: "#9467bd", description: Covers an item.}
  idle:   {color: "#bcbd22", description: No task.}
idle: idle
define:
  items: range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000)
  threats: sum(map(range(300), to=len(sorted(items))))
situations:
  - name: always
    tasks:
      - role: marker
        at: (threats, 0)
