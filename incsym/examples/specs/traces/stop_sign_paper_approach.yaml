# yaml-language-server: $schema=../../schemas/trace.schema.json
description: >
  The paper's five cells (specs/stop_sign_paper.yaml): the sign enters the
  horizon in c5 and is resolved one level per cell, exactly from c2 on; the car
  stops at the line (c1), then moves on and passes the sign.
steps:
  - {}
  - {sign: sign_present@c5}
  - {sign: sign_red@c4}
  - {sign: sign_hexagonal@c3}
  - {sign: stop_sign@c2}
  - {sign: stop_sign@c1}
  - {sign: stop_sign@c1}
  - {}
