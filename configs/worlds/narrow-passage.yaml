name: narrow-passage
description: >-
  Seven robots start in the first column and finish in the last one in reversed order, so
  their flows cross. A four-cell-thick wall (columns 8-11) leaves a single one-cell passage
  in row 4: every shortest path goes through it, the collision happens inside it, and there
  is no room for a detour (the bypassing controller of section 4.3 fails here); robots have
  to queue and take turns. Six scattered obstacles in the open parts.
thesis: >-
  Rebuilt after world 3.3b (Fig. 3.3b, world 2.3 solved with A*; Fig. 4.2 "not enough space
  for doing bypassing", Fig. 4.5 solved by replanning): R = 10, C = 20, N = 7, number of
  obstacles = 42, starts in the first and goals in the last column as in section 2.2. The
  figure is not in the text; the layout is reconstructed from the described difficulty.
map: |
  A.......@@@@.......g
  B...@...@@@@.......f
  C.......@@@@...@...e
  .....@..@@@@........
  D..................d
  ........@@@@........
  E.......@@@@..@....c
  ....@...@@@@........
  F.......@@@@....@..b
  G.......@@@@.......a
