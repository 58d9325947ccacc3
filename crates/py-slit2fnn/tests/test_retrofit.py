"""The actuator and the drive from Python: keywords and dicts reach the run
description, the drive alone is PD, bad values name the keyword."""

import numpy as np
import pytest
import slit2fnn


def test_drive_keywords_reach_the_description_and_the_report():
    res = slit2fnn.simulate(preset="sim3", drive="pd", torque_limit=7.0, encoder_counts=16384, delay=1)
    assert res["controller"] == "pd-drive+slit2fnn"
    assert res["spec"]["actuator"]["torque_limit_nm"] == 7.0
    assert res["spec"]["actuator"]["encoder_counts"] == 16384
    assert res["spec"]["drive"]["controller"]["kind"] == "pd"
    a = res["actuator"]
    assert max(a["limited_periods"]) > 0
    # Applied torques never exceed the limit.
    assert np.abs(res["tau"]).max() <= 7.0
    # Measured angles are counts: what the report replays is the same run.
    again = slit2fnn.simulate(spec=res["spec"])
    assert again["rmse_joint_rad"] == res["rmse_joint_rad"]


def test_the_drive_alone_is_pd_and_dicts_are_accepted():
    alone = slit2fnn.simulate(preset="sim1", controller="none", drive="pd")
    pd = slit2fnn.simulate(preset="sim1", controller="pd")
    assert alone["controller"] == "pd-drive"
    assert alone["rmse_joint_rad"] == pd["rmse_joint_rad"]
    pid = slit2fnn.simulate(
        preset="sim1",
        controller="none",
        drive={"kind": "pid", "kp": 80.0, "kd": 5.0, "ki": 50.0},
        drive_ticks=np.int64(4),
        actuator={"slew_nm_per_s": 2000.0},
    )
    assert pid["spec"]["drive"]["ticks"] == 4
    assert pid["spec"]["drive"]["controller"]["ki"] == 50.0
    assert pid["spec"]["actuator"]["slew_nm_per_s"] == 2000.0
    assert pid["rmse_joint_rad"] != pd["rmse_joint_rad"]


def test_the_velocity_filter_keyword_reaches_the_drive():
    kw = dict(preset="sim3", controller="none", drive="pid", drive_ticks=4, encoder_counts=16384)
    raw = slit2fnn.simulate(**kw)
    filtered = slit2fnn.simulate(velocity_filter=1e-3, **kw)
    assert filtered["spec"]["actuator"]["velocity_filter_s"] == 1e-3
    assert "velocity_filter_s" not in raw["spec"]["actuator"]
    # The filtered drive's command is calmer: its peak on joints 2 and 3.
    peak_raw, peak = raw["actuator"]["peak_command_nm"], filtered["actuator"]["peak_command_nm"]
    assert peak[1] < peak_raw[1] and peak[2] < peak_raw[2]
    again = slit2fnn.simulate(spec=filtered["spec"])
    assert again["rmse_joint_rad"] == filtered["rmse_joint_rad"]


def test_the_latency_keywords_reach_the_drive_and_the_controller():
    kw = dict(preset="sim1", duration=1.0, controller="none", drive="pd")
    base = slit2fnn.simulate(**kw)
    for key, field in (("measurement_delay", "measurement_delay_periods"), ("command_delay", "command_delay_periods")):
        late = slit2fnn.simulate(**{key: 2}, **kw)
        assert late["spec"]["actuator"][field] == 2
        assert late["rmse_joint_rad"] != base["rmse_joint_rad"]
    # The network's own delay leaves a drive alone as it was.
    assert slit2fnn.simulate(delay=2, **kw)["rmse_joint_rad"] == base["rmse_joint_rad"]


@pytest.mark.parametrize(
    "kw, words",
    [
        ({"torque_limit": -1.0}, "torque_limit_nm"),
        ({"torque_limit": float("nan")}, "torque_limit_nm"),
        ({"encoder_counts": 1}, "encoder_counts"),
        ({"delay": 5000}, "delay_periods"),
        ({"drive": "slit2fnn"}, "drive controller"),
        ({"drive": "pd", "drive_ticks": 0}, "drive ticks"),
        ({"drive": "pd", "drive_kp": -3.0}, "kp"),
        ({"actuator": {"torque_limit": 3.0}}, "torque_limit"),
        ({"measurement_delay": 1001}, "measurement_delay_periods"),
        ({"command_delay": -1}, "command_delay"),
        ({"velocity_filter": 1e-3}, r"velocity_filter_s` = 0.001 is outside \(0, 1\] s with encoder_counts set"),
        ({"velocity_filter": 0.0, "encoder_counts": 16384}, "velocity_filter_s"),
        ({"velocity_filter": 2.0, "encoder_counts": 16384}, r"\(0, 1\] s"),
    ],
)
def test_bad_actuator_and_drive_values_are_value_errors_naming_them(kw, words):
    with pytest.raises(ValueError, match=words):
        slit2fnn.simulate(preset="sim1", duration=0.1, **kw)


def test_wrong_types_are_type_errors():
    with pytest.raises(TypeError, match="drive"):
        slit2fnn.simulate(preset="sim1", duration=0.1, drive=3)
    with pytest.raises(TypeError, match="report_saturation"):
        slit2fnn.simulate(preset="sim1", duration=0.1, report_saturation="yes")
