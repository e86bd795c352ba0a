"""Requests to the task generators, one per active behavior."""

from coexistence.safety import (
    AddContactRequest,
    ContactSurface,
    EvasionRequest,
    FootstepAdaptationRequest,
    HeadTarget,
    SafetyInputs,
    SafetySupervisor,
    ScaleRequest,
    StopRequest,
    SupervisorConfig,
    TaskKind,
    Thresholds,
    UnexpectedObject,
)

TH = Thresholds(d_stop=0.5, d_evasion=1.2, d_footstep=1.5, d_track=3.0)
NEAR = UnexpectedObject(1.0, (1.0, 0.0, 1.0), (-0.5, 0.0, 0.0))
FAR = UnexpectedObject(2.0, (0.0, 2.0, 0.0))


def test_head_target_points_at_the_closest_object() -> None:
    out = SafetySupervisor(SupervisorConfig(thresholds=TH)).tick(
        SafetyInputs(0.0, 2.0, 0.0, 1.0, objects=(FAR,))
    )
    assert out.requests == (HeadTarget(2.0, (0.0, 2.0, 0.0)),)
    assert out.request(HeadTarget) == HeadTarget(2.0, (0.0, 2.0, 0.0))
    assert out.request(StopRequest) is None


def test_evasion_footstep_and_scale_requests() -> None:
    sup = SafetySupervisor(SupervisorConfig(thresholds=TH))
    out = sup.tick(SafetyInputs(0.0, 1.0, 0.0, 1.0, d_uo_rate=-1.0, objects=(NEAR, FAR)))
    assert out.request(EvasionRequest) == EvasionRequest(1.0, NEAR)
    assert out.request(FootstepAdaptationRequest) == FootstepAdaptationRequest((NEAR,))
    scale = out.request(ScaleRequest)
    assert scale is not None and scale.factor == out.scale_factor < 1.0


def test_add_contact_request_carries_the_surface() -> None:
    surface = ContactSurface((0.3, 0.4, 0.9), (0.0, -1.0, 0.0))
    out = SafetySupervisor().tick(
        SafetyInputs(
            0.0, 5.0, 0.5, 1.0, f_cs=True, contact_surface=surface, task=TaskKind.MANIPULATION
        )
    )
    assert out.request(AddContactRequest) == AddContactRequest(surface)
