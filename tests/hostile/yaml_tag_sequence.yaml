# Issue 8: a YAML tag on a list was ignored too.
roles:
  idle: {color: "#bcbd22"}
idle: idle
situations: !!python/tuple
  - name: always
    tasks: []
