# yaml-language-server: $schema=../../schemas/trace.schema.json
description: >
  The same approach seen by the baseline: nothing until the exact sign is
  resolvable 2 cells ahead.
steps:
  - {}
  - {}
  - {}
  - {}
  - {}
  - {sign: stop_sign@c2}
  - {sign: stop_sign@c1}
  - {sign: stop_sign@c0}
  - {sign: stop_sign@c0}
  - {}
