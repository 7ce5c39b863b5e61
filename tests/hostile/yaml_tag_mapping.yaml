# Issue 8: a YAML tag on a mapping was ignored, though the README says tags are refused.
roles: !!python/object/apply:os.system {args: [echo pwned]}
idle: idle
situations:
  - name: always
    tasks: []
