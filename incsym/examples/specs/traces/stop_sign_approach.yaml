# yaml-language-server: $schema=../../schemas/trace.schema.json
description: >
  A stop sign enters the horizon 5 cells ahead and is resolved one level per
  cell (presence, colour, shape, exact); the car stops at the line (c0), then
  moves on and passes the sign.
steps:
  - {}
  - {}
  - {sign: sign_present@c5}
  - {sign: sign_red@c4}
  - {sign: sign_hexagonal@c3}
  - {sign: stop_sign@c2}
  - {sign: stop_sign@c1}
  - {sign: stop_sign@c0}
  - {sign: stop_sign@c0}
  - {}
