name: tiny-corridor
description: "Two robots swapping ends of a short open corridor."
map: |
  ......
  A.@@.b
  B....a
