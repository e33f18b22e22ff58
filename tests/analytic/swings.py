"""Swing ends of a trajectory, for the limit tests."""

import numpy as np


def swing_end_amplitudes(tr, min_gap=0.2):
    """|q2| at the release and at each later reversal of q2', in rad.

    Reversals within `min_gap` s of the previous one (the duplicated switch samples,
    chatter at a swing end) are merged into it.
    """
    idx = np.concatenate([[0], np.flatnonzero(np.diff(np.sign(tr.q2dot)) != 0)])
    kept = [0]
    for i in idx[1:]:
        if tr.t[i] - tr.t[kept[-1]] > min_gap:
            kept.append(i)
    return np.abs(tr.q2[kept])
