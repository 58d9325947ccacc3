"""Every keyword's meaning: the description ``run_spec`` makes, the plan
``sweep_plan`` makes, or the exception each call below raises (a
``simulate`` case must be refused before its run), against
``golden/keywords.json``, recorded from the code before the options were
declared in one table. ``SLIT2FNN_RECORD_GOLDEN=1`` records it again;
re-record only in a commit that says which meaning changed and why."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import slit2fnn

GOLDEN = Path(__file__).parent / "golden" / "keywords.json"

#: (function, keywords); "{dir}" in a string stands for the test's folder.
CASES: list[tuple[str, dict[str, Any]]] = [
    ("run_spec", {}),
    ("run_spec", {"preset": "sim1"}),
    ("run_spec", {"preset": "sim2"}),
    ("run_spec", {"preset": "sim3", "controller": "pd", "kp": 100}),
    ("run_spec", {"trajectory": "helix", "payload": 2, "payload_at": 4}),
    ("run_spec", {"trajectory": "pick-place:1.5"}),
    ("run_spec", {"trajectory": {"kind": "circle"}}),
    ("run_spec", {"trajectory": [[0, 0, -0.6769], [0.01, 0, -0.68]], "dt": 0.5, "duration": 1}),
    ("run_spec", {"trajectory": [[0, 0, 0, -0.6769], [1, 0.01, 0, -0.68]]}),
    ("run_spec", {"payload": 0.5}),
    ("run_spec", {"preset": "sim3", "payload": 3}),
    ("run_spec", {"preset": "sim3", "payload_at": 2}),
    ("run_spec", {"duration": 2, "dt": 5e-4, "substeps": 3}),
    ("run_spec", {"preset": "sim2", "switch_at": 4}),
    ("run_spec", {"noise": 1e-4, "seed": 7}),
    ("run_spec", {"noise": 0}),
    ("run_spec", {"name": "mine", "preset": "sim1"}),
    ("run_spec", {"controller": "t1fnn", "beta": 3, "kd": 4}),
    ("run_spec", {"controller": {"kind": "pid", "ki": 300}}),
    ("run_spec", {"controller": "pid", "controller_config": {"pid": {"kp": 95}}}),
    ("run_spec", {"controller_config": {"pd": {"kp": 90, "kd": 5.5}}}),
    ("run_spec", {"controller": slit2fnn.Slit2fnn(mfs_e=3, beta=2.0)}),
    ("run_spec", {"controller": slit2fnn.T1fnn()}),
    ("run_spec", {"robot": {"arm_mass_kg": 1.2}}),
    ("run_spec", {"robot": slit2fnn.DeltaRobot(platform_mass_kg=0.9)}),
    ("run_spec", {"torque_limit": 7, "slew": 2000, "encoder_counts": 16384, "delay": 2}),
    ("run_spec", {"report_saturation": False}),
    ("run_spec", {"actuator": {"torque_limit_nm": 5.0}, "delay": 1}),
    ("run_spec", {"drive": "pid", "drive_ticks": 4, "drive_kp": 90, "drive_kd": 6}),
    ("run_spec", {"drive": {"kind": "pid", "ki": 50}}),
    ("run_spec", {"drive": "pd", "controller": "none"}),
    ("run_spec", {"drive_kp": 50}),
    ("run_spec", {"preset": "sim2", "drive": "pd"}),
    ("run_spec", {"spec": {"duration_s": 2.0}, "beta": 2}),
    ("run_spec", {"spec": "{dir}/run.toml", "duration": 3}),
    ("run_spec", {"preset": None, "payload": None}),
    ("run_spec", {"drive": "pid", "drive_ki": 40}),
    ("run_spec", {"drive_ki": 40}),
    ("run_spec", {"friction_scale": 2, "mass_scale": 1.25, "controller": "computed-torque"}),
    ("run_spec", {"robot": "{dir}/robot.toml"}),
    ("simulate", {"drive": "pid", "drive_ki": -1}),
    ("simulate", {"mass_scale": 0}),
    # Errors.
    ("simulate", {"dt": 0}),
    ("simulate", {"duration": -1}),
    ("simulate", {"payload": -1}),
    ("run_spec", {"payload_at": 9}),
    ("simulate", {"preset": "sim3", "duration": 2}),
    ("run_spec", {"switch_at": 20}),
    ("simulate", {"substeps": 0}),
    ("run_spec", {"substeps": 1.5}),
    ("run_spec", {"substeps": -1}),
    ("run_spec", {"seed": -1}),
    ("simulate", {"noise": -1}),
    ("simulate", {"torque_limit": -1}),
    ("simulate", {"encoder_counts": 1}),
    ("simulate", {"delay": 2000}),
    ("simulate", {"drive_ticks": 0}),
    ("run_spec", {"drive": "computed-torque", "drive_kp": 3}),
    ("simulate", {"drive": "slit2fnn"}),
    ("run_spec", {"drive": 3}),
    ("run_spec", {"controller": "computed-torque", "kp": 5}),
    ("run_spec", {"controller": "nope"}),
    ("run_spec", {"controller": 3}),
    ("run_spec", {"kp": "a"}),
    ("run_spec", {"report_saturation": "yes"}),
    ("run_spec", {"trajectory": "bogus"}),
    ("run_spec", {"trajectory": 3}),
    ("run_spec", {"preset": "sim4"}),
    ("run_spec", {"preset": 3}),
    ("run_spec", {"name": 3}),
    ("run_spec", {"robot": 3}),
    ("run_spec", {"controller_config": 3}),
    ("run_spec", {"actuator": {"nope": 1}}),
    ("run_spec", {"spec": {"duration_s": 2.0}, "preset": "sim1"}),
    ("run_spec", {"nope": 1}),
    ("run_spec", {"mcap": 3}),
    ("simulate", {"kp": -1}),
    ("simulate", {"log_rate": 0}),
    # Sweep plans.
    (
        "sweep_plan",
        {
            "preset": "sim1",
            "controllers": ["pd", "slit2fnn"],
            "payloads": [0, 2],
            "noise_std": [0, 1e-4],
            "kp": [80, 100],
        },
    ),
    (
        "sweep_plan",
        {
            "preset": "sim3",
            "monte_carlo": 3,
            "payloads": "0..5",
            "friction_scale": "0.5..2",
            "mass_scale": "0.8..1.2",
            "noise_std": "0..1e-4",
            "beta": "1..3",
            "kd": "4..6",
        },
    ),
    ("sweep_plan", {"controllers": "pd,t1fnn", "beta": "2,3", "seed": 9, "duration": 1}),
    ("sweep_plan", {"controllers": ["pd"], "payloads": "0..5"}),
    ("sweep_plan", {"controllers": ["pd"], "payloads": [-1, 2]}),
    ("sweep_plan", {"controllers": ["pd"], "friction_scale": [0, 1]}),
    ("sweep_plan", {"controllers": ["nope"]}),
    ("sweep_plan", {"monte_carlo": 0, "payloads": "0..1"}),
    ("sweep_plan", {"mcap": "x.mcap"}),
    ("sweep_plan", {"payloads": "a"}),
]


def _filled(value: Any, folder: str) -> Any:
    if isinstance(value, str):
        return value.replace("{dir}", folder)
    return value


def _outcome(fn: str, keywords: dict[str, Any], folder: str) -> Any:
    kw = {k: _filled(v, folder) for k, v in keywords.items()}
    try:
        if fn in ("run_spec", "simulate"):
            spec = kw.pop("spec", None)
            got: Any = getattr(slit2fnn, fn)(spec, **kw)
            if fn == "simulate":
                return {"ran": True}
        else:
            got = json.loads(slit2fnn.sweep_plan(**kw))
    except Exception as e:  # every failure is recorded with its type
        return {"raises": type(e).__name__, "message": str(e).replace(folder, "{dir}")}
    return json.loads(json.dumps(got).replace(folder, "{dir}"))


def _shown(keywords: dict[str, Any]) -> dict[str, Any]:
    """A case as JSON: a controller or robot object by its class name."""
    return {
        k: v if isinstance(v, (str, int, float, list, dict, type(None))) else type(v).__name__
        for k, v in keywords.items()
    }


def test_every_keyword_keeps_its_meaning(tmp_path: Path) -> None:
    folder = str(tmp_path)
    (tmp_path / "run.toml").write_text(_toml_of_sim3(), encoding="utf-8")
    (tmp_path / "robot.toml").write_text("arm_mass_kg = 1.2\n", encoding="utf-8")
    actual = [{"call": fn, "keywords": _shown(kw), "outcome": _outcome(fn, kw, folder)} for fn, kw in CASES]
    if os.environ.get("SLIT2FNN_RECORD_GOLDEN"):
        GOLDEN.parent.mkdir(exist_ok=True)
        GOLDEN.write_text("[\n" + ",\n".join(json.dumps(a) for a in actual) + "\n]\n", encoding="utf-8")
        return
    recorded = json.loads(GOLDEN.read_text(encoding="utf-8"))
    now = {json.dumps([a["call"], a["keywords"]]): a["outcome"] for a in actual}
    differ = [
        f"{r['call']}({r['keywords']}):\n  recorded {r['outcome']}\n  now      "
        f"{now.get(json.dumps([r['call'], r['keywords']]), 'not tested')}"
        for r in recorded
        if now.get(json.dumps([r["call"], r["keywords"]])) != r["outcome"]
    ]
    assert not differ, "\n".join(differ)


def _toml_of_sim3() -> str:
    """A run file: sim 3 with beta 3, as TOML (what `delta-cli run --print-spec` writes)."""
    return (
        'name = "sim3"\nduration_s = 8.0\n[[events]]\nkind = "payload"\nat_s = 4.0\nkg = 2.0\n'
        '[controller]\nkind = "slit2fnn"\n[controller.it2fnn]\nbeta = 3.0\n'
    )
