# Issue 8: three rankings of 10,000 items that flip with the ball (40 s a frame before):
# together they do more work than a frame allows, so the frame stops with a located error.
roles:
  marker: {color: "#9467bd", description: Covers an item.}
  idle:   {color: "#bcbd22", description: No task.}
idle: idle
define:
  items: range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000) + range(1000)
  first:
    rank: items
    by: it * sign(ball.pos.x)
    margin: 0.5
  second:
    rank: items
    by: -it * sign(ball.pos.x)
    margin: 0.5
  third:
    rank: items
    by: it * sign(ball.pos.y + 0.01)
    margin: 0.5
situations:
  - name: always
    tasks:
      - role: marker
        at: (first[0] / 10000, second[0] / 10000)
