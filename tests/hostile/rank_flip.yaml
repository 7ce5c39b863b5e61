# Issue 8: a ranking of 10,000 items whose order flips when the ball crosses halfway.
# It took 7 s a frame (insertion sort); now it re-ranks in O(n log n) within the budget.
roles:
  marker: {color: "#9467bd", description: Covers an item.}
  idle:   {color: "#bcbd22", description: No task.}
idle: idle
define:
  items: range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000)
  order:
    rank: items
    by: it * sign(ball.pos.x)
    margin: 0.5
situations:
  - name: mark_the_first
    tasks:
      - role: marker
        for_each: order[:3]
        key: it
        at: (it / 10000, 0)
