name: crossing-flows
description: >-
  Two flows in opposite directions: A and B go from the west room to the east room, C and D
  from east to west, each also switching between the upper and the lower half. Two-cell
  thick walls (columns 5-6 and 13-14) have one-cell gaps only in rows 2 and 7, so robots
  meet head-on inside the gaps (A with D in the west upper gap, B with C in the east upper
  gap) and cross each other's paths around the block in the middle room. Each wall has a
  second gap, so one robot can wait outside or take the other gap: solvable, but not by
  everyone following their own shortest path.
thesis: >-
  Rebuilt after world 2.4 (section 2.3, Fig. 2.4, hand-made against the generator's
  assumptions so that start and goal positions cause more collisions; Fig. 3.4, Table 5.5):
  R = 10, C = 20, N = 4, number of obstacles = 52. The figure is not in the text; the layout
  is reconstructed from the described difficulty.
map: |
  .....@@..@@..@@.....
  ...@.@@......@@.@...
  .A................b.
  .d...@@......@@...C.
  ..@..@@.@@@@.@@..@..
  ..@..@@.@@@@.@@..@..
  .c...@@......@@...D.
  .B................a.
  ...@.@@......@@.@...
  .....@@..@@..@@.....
