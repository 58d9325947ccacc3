"""Measurements behind docs/REPRODUCTION.md, from the committed code.

Run from the repository root with the slit2fnn module installed (./scripts/test
builds it into .venv):

    .venv/bin/python docs/reproduction/analysis.py > /tmp/analysis.md

Every number it prints comes from slit2fnn.simulate (the Rust crates).
"""

import statistics as st

import numpy as np

import slit2fnn as s


def j(r):
    return "/".join(f"{e:.4f}" for e in r["rmse_joint_rad"])


def tk(r):
    """The takeover time in s to the millisecond (it accumulates k * dt), or none."""
    t = r["takeover_time_s"]
    return "none" if t is None else f"{t:.3f}"


def run(**kw):
    kw.setdefault("trajectory", "circle")
    kw.setdefault("payload", 0.0)
    return s.simulate(**kw)


print("## Arm orientation and the PD pattern (sim 1, PD)\n")
print("| shoulder offset (deg) | PD joint RMSE (rad) | pattern |")
print("|---|---|---|")
for off in range(0, 120, 10):
    r = run(controller="pd", robot={"shoulder_angles_deg": [off, off + 120, off + 240]})
    e = r["rmse_joint_rad"]
    order = " > ".join(f"j{k + 1}" for k in np.argsort(e)[::-1])
    print(f"| {off} | {j(r)} | {order} |")

print("\n## Payload and PD\n")
print("| trajectory | payload | PD joint RMSE (rad) | SLIT2FNN joint RMSE (rad) |")
print("|---|---|---|---|")
for traj in ["circle", "helix"]:
    for pl, at in [(0.0, 4.0), (2.0, 4.0), (2.0, 0.0), (5.0, 0.0)]:
        a = run(trajectory=traj, controller="pd", payload=pl, payload_at=at)
        b = run(trajectory=traj, controller="slit2fnn", payload=pl, payload_at=at)
        when = "" if pl == 0 else (f" from {at:.0f} s" if at > 0 else " from 0 s")
        print(f"| {traj} | {pl:.0f} kg{when} | {j(a)} | {j(b)} |")

print("\n## The parameter q and the regularization of Eq. (40) (sim 1)\n")
print("| q_epsilon (N·m) | joint RMSE (rad) | q at a bound after 2 s | q std after 2 s | q autocorrelation at 4 s lag | takeover (s) |")
print("|---|---|---|---|---|---|")
for eps in [0.01, 0.1, 1.0, 10.0]:
    r = run(controller="slit2fnn", controller_config={"network": {"it2fnn": {"guards": {"q_epsilon": eps}}}})
    q = r["learning_q"][r["t"] >= 2.0]
    at_bound = np.mean((q <= 1e-12) | (q >= 1 - 1e-12))
    lag = 4000
    ac = np.mean([np.corrcoef(q[:-lag, k], q[lag:, k])[0, 1] if q[:, k].std() > 0 else float("nan") for k in range(3)])
    print(f"| {eps} | {j(r)} | {100 * at_bound:.0f} % | {q.std():.3f} | {ac:.2f} | {tk(r)} |")

print("\n## Learning speed: takeover against beta (sim 1)\n")
print("| beta (N·m/s) | joint RMSE (rad) | takeover (s) | guard actions |")
print("|---|---|---|---|")
for beta in [0.5, 1.0, 2.0, 4.0, 8.0]:
    r = run(controller="slit2fnn", controller_config={"network": {"it2fnn": {"beta": beta}}})
    g = sum(r["guard_counts"].values())
    print(f"| {beta} | {j(r)} | {tk(r)} | {g} |")

print("\n## Baselines\n")
ctls = [("pd", {}), ("pid", {}), ("pd-gravity", {}), ("computed-torque", {}),
        ("computed-torque", {"computed_torque": {"mass_scale": 1.2}}), ("t1fnn", {}), ("slit2fnn", {})]
scen = [("sim1", dict(trajectory="circle", payload=0.0)), ("sim2 (8-16 s)", dict(trajectory="circle", payload=0.0, duration=16.0, switch_at=8.0)),
        ("sim3", dict(trajectory="helix", payload=2.0, payload_at=4.0)), ("pick-place, 2 kg from 0 s", dict(trajectory="pick-place", payload=2.0, payload_at=0.0))]
for name, kw in scen:
    print(f"\n### {name}\n")
    print("| controller | joint RMSE (rad) | position RMSE x/y/z (m) |")
    print("|---|---|---|")
    for c, cfg in ctls:
        if "sim2" in name and c in ("pd",):
            pass
        r = s.simulate(controller=c, controller_config=cfg or None, **kw)
        m = r["window"] if "sim2" in name else r
        label = c + (" (model +20 % mass)" if cfg else "")
        jr = "/".join(f"{e:.4f}" for e in m["rmse_joint_rad"])
        pr = "/".join(f"{e:.2e}" for e in m["rmse_position_m"])
        print(f"| {label} | {jr} | {pr} |")

print("\n## Ablations (sim 3)\n")
print("| change | joint RMSE (rad) | takeover (s) | guard actions |")
print("|---|---|---|---|")
abl = [("default (2x2, beta 2, delta 0.05, 1 kHz)", {}, {}),
       ("3x3 MFs", {"network": {"mfs_e": 3, "mfs_de": 3}}, {}),
       ("5x5 MFs", {"network": {"mfs_e": 5, "mfs_de": 5}}, {}),
       ("beta 1", {"network": {"it2fnn": {"beta": 1.0}}}, {}),
       ("beta 4", {"network": {"it2fnn": {"beta": 4.0}}}, {}),
       ("delta 0.01", {"network": {"it2fnn": {"delta": 0.01}}}, {}),
       ("delta 0.5", {"network": {"it2fnn": {"delta": 0.5}}}, {}),
       ("500 Hz control", {}, {"dt": 2e-3}),
       ("4 kHz control", {}, {"dt": 2.5e-4}),
       ("alpha_max_ratio 0.5", {"network": {"it2fnn": {"guards": {"alpha_max_ratio": 0.5}}}}, {}),
       ("c bounds 0.5..2 x c0", {"network": {"it2fnn": {"guards": {"c_min_ratio": 0.5, "c_max_ratio": 2.0}}}}, {}),
       ("c bounds 0.1..10 x c0", {"network": {"it2fnn": {"guards": {"c_min_ratio": 0.1, "c_max_ratio": 10.0}}}}, {}),
       ("q_epsilon 0.01", {"network": {"it2fnn": {"guards": {"q_epsilon": 0.01}}}}, {})]
for label, cfg, kw in abl:
    r = s.simulate(preset="sim3", controller="slit2fnn", controller_config=cfg or None, **kw)
    g = r["guard_counts"]
    gs = ", ".join(f"{k} {v}" for k, v in g.items() if v)
    print(f"| {label} | {j(r)} | {tk(r)} | {gs} |")
