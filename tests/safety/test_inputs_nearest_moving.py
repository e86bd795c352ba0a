"""``nearest_moving``: the object velocity/force scaling reads (sec. 6.3) is the closest one
perception does not mark static, shared by the supervisor's scale factor and the loop's
directional scaling of a walk."""

from coexistence.safety import UnexpectedObject, nearest_moving


def test_the_nearest_object_not_marked_static_the_first_of_equals() -> None:
    wall = UnexpectedObject(0.1, (0.1, 0.0, 0.0), static=True)
    far = UnexpectedObject(0.9, (0.9, 0.0, 0.0))
    near = UnexpectedObject(0.4, (0.0, 0.4, 0.0))
    twin = UnexpectedObject(0.4, (0.0, -0.4, 0.0))
    assert nearest_moving((wall, far, near, twin)) is near
    assert nearest_moving((wall,)) is None
    assert nearest_moving(()) is None
