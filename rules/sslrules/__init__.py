"""The league's rules, apart from the coach's playbook: the zones each referee command forbids,
the nearest legal point, and whether the ball is in play.

May import the core's world, geometry and shapes only.
"""
