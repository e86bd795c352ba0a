"""The decision-vector index map."""

from coexistence.gait.ismpc.layout import DecisionLayout


def test_slices_partition_the_vector():
    for layout in (DecisionLayout(60, 2), DecisionLayout(60, 3, with_yaw=True)):
        covered = []
        for sl in (
            layout.zmp_velocity_x,
            layout.zmp_velocity_y,
            layout.footstep_x,
            layout.footstep_y,
            layout.footstep_yaw,
        ):
            covered += list(range(layout.size))[sl]
        assert covered == list(range(layout.size))
