"""The one place that turns a joint action into moves: static checks, then conflict refusals.

All robots move at once. A move is refused (the robot stays) if it leaves the grid, enters
an obstacle or cuts a corner (static checks, from the grid's move masks), or if it would
make a vertex conflict, a swap or a crossing with another robot (dynamic checks). The
dynamic rule is evaluated in rounds, without priorities, so the result does not depend on
robot order:

1. Every moving robot that swaps cells with another moving robot, or whose diagonal move
   crosses another moving robot's diagonal through the same 2x2 block centre, is refused.
   Both robots of such a pair are refused together.
2. Every still-moving robot whose target cell is also claimed by another robot (another
   mover's target, or the cell of a robot that stays) is refused. Repeat until no cell is
   claimed twice: a refused robot now claims its own cell, which can refuse a robot that
   followed it (refusals cascade along chains of followers).

Following a robot that leaves its cell in the same step is allowed, so rotations of three or
more robots go through; a rotation of two is a swap and is refused. Swaps and crossings need
two movers, and refusals only ever stop movers, so they are checked once, in the first round.
"""

from __future__ import annotations

import numpy as np


def static_valid(
    positions: np.ndarray, actions: np.ndarray, move_masks: np.ndarray
) -> np.ndarray:
    """Whether each robot's action is a move the grid allows from its cell (wait counts as invalid).

    ``move_masks`` is ``GridGraph.move_masks()``: (H, W, n_moves), moves in action order
    without wait, so action ``a > 0`` reads column ``a - 1``.
    """
    moving = actions > 0
    valid = np.zeros(len(actions), dtype=bool)
    idx = np.flatnonzero(moving)
    if idx.size:
        valid[idx] = move_masks[positions[idx, 0], positions[idx, 1], actions[idx] - 1]
    return valid


def resolve_moves(
    positions: np.ndarray,
    targets: np.ndarray,
    moving: np.ndarray,
    present: np.ndarray,
    occupancy: np.ndarray,
) -> np.ndarray:
    """Return the mask of robots whose move goes through.

    positions, targets: (N, 2) int cells; ``moving``: robots that attempt a statically
    valid move (targets of the others are ignored); ``present``: robots on the grid;
    ``occupancy``: (H, W) int, the index of the robot in each cell or -1 (present robots only).
    """
    width = occupancy.shape[1]
    moving = moving & present
    pos_id = positions[:, 0] * width + positions[:, 1]
    tgt_id = np.where(moving, targets[:, 0] * width + targets[:, 1], pos_id)
    flat_occ = occupancy.reshape(-1)

    movers = np.flatnonzero(moving)
    if movers.size == 0:
        return moving
    refuse = np.zeros(len(moving), dtype=bool)

    # Round 1a: swaps. The robot standing on my target moves onto my cell.
    other = flat_occ[tgt_id[movers]]
    has_other = other >= 0
    o = other[has_other]
    m = movers[has_other]
    swap = moving[o] & (tgt_id[o] == pos_id[m])
    refuse[m[swap]] = True

    # Round 1b: crossings. My diagonal (r, c) -> (r+dr, c+dc) against the other diagonal of the
    # same block, in either direction: (r, c+dc) -> (r+dr, c) or (r+dr, c) -> (r, c+dc).
    d = targets[movers] - positions[movers]
    diag = (d[:, 0] != 0) & (d[:, 1] != 0)
    if diag.any():
        m = movers[diag]
        r, c = positions[m, 0], positions[m, 1]
        dr, dc = d[diag, 0], d[diag, 1]
        side_a = r * width + (c + dc)  # (r, c+dc)
        side_b = (r + dr) * width + c  # (r+dr, c)
        crossed = np.zeros(len(m), dtype=bool)
        for here, there in ((side_a, side_b), (side_b, side_a)):
            k = flat_occ[here]
            ok = k >= 0
            kk = np.where(ok, k, 0)
            crossed |= ok & moving[kk] & (tgt_id[kk] == there)
        refuse[m[crossed]] = True

    moving = moving & ~refuse
    tgt_id = np.where(moving, tgt_id, pos_id)

    # Round 2..: vertex conflicts, cascading until every claimed cell has one claimant.
    present_idx = np.flatnonzero(present)
    while True:
        claims = tgt_id[present_idx]
        uniq, inverse, counts = np.unique(claims, return_inverse=True, return_counts=True)
        doubled = np.zeros(len(moving), dtype=bool)
        doubled[present_idx] = counts[inverse] > 1
        conflict = moving & doubled
        if not conflict.any():
            return moving
        moving = moving & ~conflict
        tgt_id = np.where(conflict, pos_id, tgt_id)
