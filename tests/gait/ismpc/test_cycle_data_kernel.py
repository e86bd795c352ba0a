"""The compiled cycle kernels on hand-made cases (the solver tests compare them with the
numpy code on real stage inputs)."""

from __future__ import annotations

import numpy as np

from coexistence.gait.ismpc.cycle_data_kernel import shift_active


def test_the_active_set_moves_one_sample_and_by_the_touched_down_footsteps() -> None:
    n, m_prev, m = 3, 2, 3
    # ZMP x rows 1, 2, 3; ZMP y rows 4, 5, 6; footsteps x (7, 8), y (9, 10); one more row
    previous = np.array([1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11], dtype=float)
    out = np.full(2 * n + 2 * m + 1, np.nan)
    shift_active(previous, n, 2, m_prev, m, 1, out)
    # one sample earlier, the last repeated; footstep 1 of before is footstep 0 now; footsteps
    # 1 and 2 are new to the horizon (inactive); the row after them is left at 0
    expected = [2, 3, 3, 5, 6, 6, 8, 0, 0, 10, 0, 0, 0]
    np.testing.assert_array_equal(out, expected)
    shift_active(previous, n, 2, m_prev, 2, 0, out[: 2 * n + 4])  # nothing touched down
    np.testing.assert_array_equal(out[: 2 * n + 4], [2, 3, 3, 5, 6, 6, 7, 8, 9, 10])
