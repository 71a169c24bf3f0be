name: tiny-open
description: "Three robots crossing a small open room with one pillar."
map: |
  A......a
  B..@@..b
  C......c
